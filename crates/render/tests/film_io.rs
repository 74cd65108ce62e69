//! The film's statistics and merge determinism, and image files: round trips,
//! Mitsuba's reference files, and errors (never panics) on bad files.

use std::fs;
use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};
use render::film::{Film, FilmError, FilmTile, TileRect};
use render::image_io::{
    Image, ImageError, ImageFormat, WriteOptions, exr_spp, linear_to_srgb, read_image,
    srgb_to_linear, write_image,
};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// An empty directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("film_io")
        .join(test);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// SplitMix64: reproducible test values without the sampling crate.
struct Values(u64);

impl Values {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    fn rgb(&mut self, scale: f32) -> Vec3 {
        Vec3::new(self.unit(), self.unit(), self.unit()) * scale
    }
}

/// `n(x, y)` samples per pixel from `values`, fed pass by pass: pass `k`
/// holds samples `[bounds[k], bounds[k + 1])` of every pixel, each pass
/// tiled by `tile_size`; even passes are merged as a whole pass (in parallel),
/// odd ones tile by tile in reverse order.
fn render(film: &mut Film, samples: &[Vec<Vec3>], bounds: &[usize], tile_size: u32) {
    let width = film.width() as usize;
    for (k, pass) in bounds.windows(2).enumerate() {
        let mut tiles: Vec<FilmTile> = film
            .tiles(tile_size)
            .into_iter()
            .map(FilmTile::new)
            .collect();
        for tile in &mut tiles {
            let rect = tile.rect();
            for y in rect.y0..rect.y1 {
                for x in rect.x0..rect.x1 {
                    let pixel = &samples[y as usize * width + x as usize];
                    for &s in &pixel[pass[0].min(pixel.len())..pass[1].min(pixel.len())] {
                        tile.add_sample(x, y, s);
                    }
                }
            }
        }
        if k % 2 == 0 {
            film.merge_pass(tile_size, &tiles);
        } else {
            for tile in tiles.iter().rev() {
                film.merge_tile(tile);
            }
        }
    }
}

/// Per-pixel sample lists of a `width` × `height` film, `counts` cycling.
fn sample_lists(width: u32, height: u32, counts: &[usize], seed: u64) -> Vec<Vec<Vec3>> {
    let mut values = Values(seed);
    (0..(width * height) as usize)
        .map(|i| {
            (0..counts[i % counts.len()])
                .map(|_| values.rgb(3.0))
                .collect()
        })
        .collect()
}

/// Mean and variance of the mean by the direct two-pass formula.
fn two_pass(samples: &[Vec3]) -> (DVec3, DVec3) {
    let n = samples.len() as f64;
    let mut sum = DVec3::ZERO;
    for s in samples {
        sum += s.as_dvec3();
    }
    let mean = sum / n;
    let mut squares = DVec3::ZERO;
    for s in samples {
        let d = s.as_dvec3() - mean;
        squares += d * d;
    }
    (mean, squares / (n - 1.0) / n)
}

#[test]
fn mean_and_variance_of_the_mean_equal_a_two_pass_computation() {
    let (width, height) = (5, 3);
    let samples = sample_lists(width, height, &[7, 2, 19, 31], 1);
    let mut film = Film::new(width, height);
    render(&mut film, &samples, &[0, usize::MAX], 2);
    let (mean, variance) = (film.mean_image(), film.variance_of_mean_image());
    for y in 0..height {
        for x in 0..width {
            let (m, v) = two_pass(&samples[(y * width + x) as usize]);
            let p = film.pixel(x, y);
            // The same sums in the same order: the mean is bit-identical.
            assert_eq!(p.mean(), m);
            assert_eq!(mean.get(x, y), m.as_vec3());
            let error = (p.variance_of_mean() - v).abs().max_element();
            assert!(
                error <= 1e-12 * v.max_element(),
                "{x},{y}: {v} vs {}",
                p.variance_of_mean()
            );
            assert!(
                (variance.get(x, y) - v.as_vec3()).abs().max_element()
                    <= 1e-6 * v.max_element() as f32
            );
        }
    }
    assert_eq!(
        film.total_samples(),
        samples.iter().map(|s| s.len() as u64).sum::<u64>()
    );
}

#[test]
fn variance_of_the_mean_is_exact_for_dyadic_samples() {
    // Multiples of 1/8, eight per pixel: every sum and square is exact in f64,
    // so the one-pass and two-pass formulas give the same bits.
    let mut values = Values(2);
    let samples: Vec<Vec<Vec3>> = (0..4)
        .map(|_| {
            (0..8)
                .map(|_| Vec3::from_array([0; 3].map(|_| (values.next_u64() % 32) as f32 / 8.0)))
                .collect()
        })
        .collect();
    let mut film = Film::new(2, 2);
    render(&mut film, &samples, &[0, 8], 1);
    for (i, s) in samples.iter().enumerate() {
        let (m, v) = two_pass(s);
        let p = film.pixel(i as u32 % 2, i as u32 / 2);
        assert_eq!((p.mean(), p.variance_of_mean()), (m, v));
    }
}

#[test]
fn pixels_with_fewer_than_two_samples_have_zero_variance() {
    let mut film = Film::new(2, 1);
    let mut tile = FilmTile::new(film.tiles(16)[0]);
    assert!(tile.add_sample(1, 0, Vec3::new(1.0, 2.0, 3.0)));
    film.merge_tile(&tile);
    assert_eq!(
        film.mean_image().pixels(),
        &[Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0)]
    );
    assert_eq!(film.variance_of_mean_image().pixels(), &[Vec3::ZERO; 2]);
}

#[test]
fn non_finite_samples_are_rejected_and_counted() {
    let mut film = Film::new(3, 1);
    let mut tile = FilmTile::new(film.tiles(2)[0]);
    assert!(tile.add_sample(0, 0, Vec3::splat(0.5)));
    assert!(!tile.add_sample(0, 0, Vec3::new(f32::NAN, 0.0, 0.0)));
    assert!(!tile.add_sample(1, 0, Vec3::new(0.0, f32::INFINITY, 0.0)));
    assert!(!tile.add_sample(1, 0, Vec3::new(0.0, 0.0, f32::NEG_INFINITY)));
    assert_eq!(tile.rejected_samples(), 3);
    film.merge_tile(&tile);
    film.merge_tile(&tile);
    assert_eq!(film.rejected_samples(), 6);
    assert_eq!(film.total_samples(), 2);
    assert_eq!(film.pixel(0, 0).count, 2);
    assert_eq!(film.pixel(1, 0).count, 0);
    assert_eq!(film.mean_image().get(0, 0), Vec3::splat(0.5));
    assert!(film.mean_image().pixels().iter().all(|p| p.is_finite()));
}

#[test]
fn samples_beyond_the_fixed_point_range_are_rejected_and_the_limit_itself_is_exact() {
    let mut film = Film::new(1, 1);
    let mut tile = FilmTile::new(film.tiles(1)[0]);
    let limit = render::film::MAX_SAMPLE;
    assert!(tile.add_sample(0, 0, Vec3::new(limit, -limit, 0.0)));
    assert!(!tile.add_sample(0, 0, Vec3::new(limit * 1.01, 0.0, 0.0)));
    assert!(!tile.add_sample(0, 0, Vec3::new(0.0, 0.0, -limit * 1.01)));
    // The smallest f32 the fixed point holds exactly, and a subnormal that rounds to 0.
    assert!(tile.add_sample(0, 0, Vec3::new(0.0, 2f32.powi(-41), 1e-40)));
    film.merge_tile(&tile);
    assert_eq!(film.rejected_samples(), 2);
    let p = film.pixel(0, 0);
    assert_eq!(p.count, 2);
    assert_eq!(
        p.sum(),
        DVec3::new(limit as f64, -(limit as f64) + 2f64.powi(-41), 0.0)
    );
    assert_eq!(p.sum[0], 1i128 << 88);
    assert_eq!(p.sum_sq[0], 1i128 << 88);
}

#[test]
fn a_whole_tile_of_samples_adds_as_sample_by_sample() {
    // Every tile of a 7 × 5 film (edge tiles narrower), with black, negative,
    // rejected and ordinary samples.
    let film = Film::new(7, 5);
    let mut values = Values(11);
    let specials = [
        Vec3::ZERO,
        Vec3::new(-0.25, 3.0, 0.0),
        Vec3::new(f32::NAN, 1.0, 1.0),
        Vec3::splat(render::film::MAX_SAMPLE * 2.0),
    ];
    for rect in film.tiles(4) {
        let (mut one_by_one, mut whole) = (FilmTile::new(rect), FilmTile::new(rect));
        for _ in 0..3 {
            let mut samples = Vec::new();
            for y in rect.y0..rect.y1 {
                for x in rect.x0..rect.x1 {
                    let i = (values.next_u64() % 8) as usize;
                    let s = specials.get(i).copied().unwrap_or_else(|| values.rgb(4.0));
                    one_by_one.add_sample(x, y, s);
                    samples.push(s);
                }
            }
            whole.add_samples(samples.into_iter());
        }
        assert!(one_by_one.rejected_samples() > 0, "{rect:?}");
        assert_eq!(whole, one_by_one, "{rect:?}");
    }
}

#[test]
#[should_panic(expected = "one sample per pixel")]
fn a_whole_tile_needs_one_sample_per_pixel() {
    let film = Film::new(4, 4);
    FilmTile::new(film.tiles(2)[0]).add_samples([Vec3::ONE; 3].into_iter());
}

#[test]
#[should_panic(expected = "outside tile")]
fn a_sample_outside_its_tile_panics() {
    let film = Film::new(4, 4);
    FilmTile::new(film.tiles(2)[0]).add_sample(2, 0, Vec3::ONE);
}

#[test]
fn tiles_cover_the_film_once_in_row_major_order() {
    let film = Film::new(10, 7);
    let tiles = film.tiles(4);
    assert_eq!(tiles.len(), 3 * 2);
    assert_eq!(
        tiles[0],
        TileRect {
            x0: 0,
            y0: 0,
            x1: 4,
            y1: 4
        }
    );
    assert_eq!(
        tiles[2],
        TileRect {
            x0: 8,
            y0: 0,
            x1: 10,
            y1: 4
        }
    );
    assert_eq!(
        tiles[5],
        TileRect {
            x0: 8,
            y0: 4,
            x1: 10,
            y1: 7
        }
    );
    let mut covered = vec![0; 70];
    for t in &tiles {
        for y in t.y0..t.y1 {
            for x in t.x0..t.x1 {
                covered[(y * 10 + x) as usize] += 1;
            }
        }
    }
    assert!(covered.iter().all(|&c| c == 1));
    assert_eq!(film.tiles(0).len(), 70);
    assert!(Film::new(0, 5).tiles(4).is_empty());
}

#[test]
fn films_merged_in_any_grouping_equal_the_single_render_bit_for_bit() {
    let (width, height) = (7, 5);
    let samples = sample_lists(width, height, &[12, 5, 9], 3);
    let bounds = [0, 4, 7, 12];
    // One render of three passes, tiled two ways (tile order must not matter).
    let mut single = Film::new(width, height);
    render(&mut single, &samples, &bounds, 3);
    let mut retiled = Film::new(width, height);
    render(&mut retiled, &samples, &bounds, 2);
    assert_eq!(single.to_bytes(), retiled.to_bytes());
    // Three renders of one pass each, merged in pass order.
    let mut merged = Film::new(width, height);
    for pass in bounds.windows(2) {
        let mut part = Film::new(width, height);
        render(&mut part, &samples, pass, 4);
        merged.merge(&part).unwrap();
    }
    assert_eq!(merged.to_bytes(), single.to_bytes());
    // Multi-pass parts merged either way round: exact sums do not care.
    let mut first_two = Film::new(width, height);
    render(&mut first_two, &samples, &bounds[..3], 2);
    let mut last = Film::new(width, height);
    render(&mut last, &samples, &bounds[2..], 3);
    let mut ab = first_two.clone();
    ab.merge(&last).unwrap();
    last.merge(&first_two).unwrap();
    assert_eq!(ab.to_bytes(), single.to_bytes());
    assert_eq!(last.to_bytes(), single.to_bytes());
    // Resuming a saved two-pass render with the third pass is bit-identical too.
    let mut resumed = Film::new(width, height);
    render(&mut resumed, &samples, &bounds[..3], 3);
    let mut resumed = Film::from_bytes(&resumed.to_bytes()).unwrap();
    render(&mut resumed, &samples, &bounds[2..], 5);
    assert_eq!(resumed, single);
}

#[test]
fn films_of_different_sizes_do_not_merge() {
    let mut a = Film::new(2, 3);
    assert_eq!(
        a.merge(&Film::new(3, 2)),
        Err(FilmError::SizeMismatch {
            ours: (2, 3),
            theirs: (3, 2)
        })
    );
}

#[test]
fn film_state_round_trips_through_bytes_and_rejects_bad_bytes() {
    let samples = sample_lists(3, 2, &[3, 0, 5], 4);
    let mut film = Film::new(3, 2);
    render(&mut film, &samples, &[0, 5], 2);
    let mut tile = FilmTile::new(film.tiles(8)[0]);
    tile.add_sample(0, 0, Vec3::NAN);
    film.merge_tile(&tile);
    let bytes = film.to_bytes();
    // Header, 104 bytes per pixel, checksum.
    assert_eq!(bytes.len(), 28 + 6 * 104 + 8);
    assert_eq!(Film::from_bytes(&bytes).unwrap(), film);
    assert_eq!(Film::from_state(film.state().clone()).unwrap(), film);

    assert_eq!(Film::from_bytes(b"PF\n"), Err(FilmError::NotAFilmState));
    for n in [bytes.len() - 1, 30, 10] {
        assert_eq!(
            Film::from_bytes(&bytes[..n]),
            Err(FilmError::Corrupted),
            "{n} bytes"
        );
    }
    for i in 12..bytes.len() {
        let mut flipped = bytes.clone();
        flipped[i] ^= 0x80;
        assert_eq!(
            Film::from_bytes(&flipped),
            Err(FilmError::Corrupted),
            "byte {i}"
        );
    }
    let mut old = bytes.clone();
    old[8] = 1;
    assert_eq!(
        Film::from_bytes(&old),
        Err(FilmError::UnsupportedVersion { found: 1 })
    );
    // A consistent checksum over a header whose size disagrees with the data.
    let mut huge = bytes[..bytes.len() - 8].to_vec();
    huge[12..20].fill(0xff);
    let huge = render::hash::seal(huge);
    assert!(matches!(
        Film::from_bytes(&huge),
        Err(FilmError::WrongLength { .. })
    ));
    let mut state = film.into_state();
    state.pixels.pop();
    assert!(matches!(
        Film::from_state(state),
        Err(FilmError::WrongLength {
            what: "pixels",
            expected: 6,
            found: 5
        })
    ));
}

/// A 13 × 7 image (not square, so a transposition shows) with negative, tiny
/// and huge values.
fn test_image() -> Image {
    Image::from_fn(13, 7, |x, y| {
        let (x, y) = (x as f32, y as f32);
        Vec3::new(
            x / 13.0 - 0.25,
            (y * 0.37 + 1e-3).powi(3) * 1e4,
            1e-20 * (x + 1.0) + y,
        )
    })
}

/// An image of positive values in [0, 1].
fn unit_image() -> Image {
    let mut values = Values(5);
    Image::from_fn(13, 7, |_, _| values.rgb(1.0))
}

#[test]
fn exr_round_trip_is_bit_exact() {
    let path = scratch("exr").join("image.exr");
    let image = test_image();
    write_image(&path, &image, &WriteOptions::default()).unwrap();
    assert_eq!(read_image(&path).unwrap(), image);
}

#[test]
fn exr_spp_attribute_round_trips_and_other_files_have_none() {
    let dir = scratch("exr-spp");
    let image = test_image();
    let with = WriteOptions {
        spp: Some(1234),
        ..WriteOptions::default()
    };
    write_image(&dir.join("spp.exr"), &image, &with).unwrap();
    assert_eq!(exr_spp(&dir.join("spp.exr")), Some(1234));
    assert_eq!(read_image(&dir.join("spp.exr")).unwrap(), image);
    write_image(&dir.join("plain.exr"), &image, &WriteOptions::default()).unwrap();
    assert_eq!(exr_spp(&dir.join("plain.exr")), None);
    write_image(&dir.join("spp.pfm"), &image, &with).unwrap();
    assert_eq!(exr_spp(&dir.join("spp.pfm")), None);
    assert_eq!(exr_spp(&dir.join("missing.exr")), None);
}

#[test]
fn pfm_round_trip_is_bit_exact_and_stores_rows_bottom_up() {
    let path = scratch("pfm").join("image.pfm");
    let image = test_image();
    write_image(&path, &image, &WriteOptions::default()).unwrap();
    let bytes = fs::read(&path).unwrap();
    let header = b"PF\n13 7\n-1.0\n";
    assert_eq!(&bytes[..header.len()], header);
    assert_eq!(bytes.len(), header.len() + 13 * 7 * 12);
    let first = f32::from_le_bytes(bytes[header.len()..header.len() + 4].try_into().unwrap());
    assert_eq!(first, image.get(0, 6).x);
    assert_eq!(read_image(&path).unwrap(), image);
}

#[test]
fn pfm_reads_big_endian_colour_and_grey() {
    let dir = scratch("pfm_variants");
    let big = dir.join("big.pfm");
    let mut bytes = b"PF\n2 1\n1.0\n".to_vec();
    for v in [1.0f32, 2.0, 3.0, -4.0, 5.5, 6.25] {
        bytes.extend_from_slice(&v.to_be_bytes());
    }
    fs::write(&big, &bytes).unwrap();
    let image = read_image(&big).unwrap();
    assert_eq!(
        image.pixels(),
        &[Vec3::new(1.0, 2.0, 3.0), Vec3::new(-4.0, 5.5, 6.25)]
    );

    let grey = dir.join("grey.pfm");
    let mut bytes = b"Pf 1 2 -1 ".to_vec();
    for v in [0.5f32, 0.75] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    fs::write(&grey, &bytes).unwrap();
    // Rows bottom to top: the first value is the bottom row.
    assert_eq!(
        read_image(&grey).unwrap().pixels(),
        &[Vec3::splat(0.75), Vec3::splat(0.5)]
    );
}

#[test]
fn hdr_round_trip_within_rgbe_precision() {
    let dir = scratch("hdr");
    let base = unit_image();
    let image = Image::from_fn(13, 7, |x, y| base.get(x, y) * 10f32.powi(y as i32 - 3));
    let path = dir.join("image.hdr");
    write_image(&path, &image, &WriteOptions::default()).unwrap();
    let read = read_image(&path).unwrap();
    for (r, o) in read.pixels().iter().zip(image.pixels()) {
        // An 8-bit mantissa truncated against the largest channel.
        let error = (*o - *r).max_element();
        assert!(
            r.cmple(*o).all() && error <= o.max_element() / 128.0,
            "{o} read as {r}"
        );
    }
    // Values RGBE cannot hold become 0.
    let odd = Image::from_fn(3, 1, |x, _| {
        [
            Vec3::new(f32::NAN, 1.0, -2.0),
            Vec3::splat(1e-40),
            Vec3::ONE,
        ][x as usize]
    });
    let path = dir.join("odd.hdr");
    write_image(&path, &odd, &WriteOptions::default()).unwrap();
    assert_eq!(
        read_image(&path).unwrap().pixels(),
        &[Vec3::new(0.0, 1.0, 0.0), Vec3::ZERO, Vec3::ONE]
    );
}

#[test]
fn png_round_trip_within_one_srgb_code_and_applies_exposure() {
    let dir = scratch("png");
    let image = unit_image();
    let path = dir.join("image.png");
    write_image(&path, &image, &WriteOptions::default()).unwrap();
    let read = read_image(&path).unwrap();
    for (r, o) in read.pixels().iter().zip(image.pixels()) {
        for c in 0..3 {
            let error = (linear_to_srgb(r[c]) - linear_to_srgb(o[c])).abs();
            assert!(error <= 0.5 / 255.0 + 1e-6, "{o} read as {r}");
        }
    }
    // One stop up of half the image is the image itself.
    let half = Image::from_fn(13, 7, |x, y| image.get(x, y) * 0.5);
    let brighter = dir.join("brighter.png");
    write_image(
        &brighter,
        &half,
        &WriteOptions {
            exposure_stops: 1.0,
            ..WriteOptions::default()
        },
    )
    .unwrap();
    assert_eq!(fs::read(&brighter).unwrap(), fs::read(&path).unwrap());
    // Out of range values are clamped.
    let clamped = Image::from_fn(3, 1, |x, _| {
        [Vec3::splat(-1.0), Vec3::splat(7.0), Vec3::NAN][x as usize]
    });
    let path = dir.join("clamped.png");
    write_image(&path, &clamped, &WriteOptions::default()).unwrap();
    assert_eq!(
        read_image(&path).unwrap().pixels(),
        &[Vec3::ZERO, Vec3::ONE, Vec3::ZERO]
    );
}

#[test]
fn srgb_transfer_function_is_the_exact_piecewise_curve() {
    assert_eq!(linear_to_srgb(0.0), 0.0);
    assert_eq!(linear_to_srgb(1.0), 1.0);
    assert_eq!(linear_to_srgb(0.002), 12.92 * 0.002);
    assert!((f64::from(linear_to_srgb(0.5)) - 0.735_356_983_052_449_5).abs() < 1e-7);
    assert!((f64::from(linear_to_srgb(0.18)) - 0.461_356_129_500_441_8).abs() < 1e-7);
    // The two pieces meet at the threshold.
    assert!((linear_to_srgb(0.003_130_8) - 0.040_45).abs() < 1e-6);
    for i in 0..=255 {
        let c = i as f32 / 255.0;
        assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-6);
    }
    // Linear 0.5 is code 188 (0.7354 × 255 = 187.52, rounded).
    let path = scratch("srgb").join("grey.png");
    write_image(
        &path,
        &Image::from_fn(1, 1, |_, _| Vec3::splat(0.5)),
        &WriteOptions::default(),
    )
    .unwrap();
    let read = read_image(&path).unwrap().get(0, 0);
    assert!(
        (read - Vec3::splat(srgb_to_linear(188.0 / 255.0)))
            .abs()
            .max_element()
            < 1e-7
    );
}

#[test]
fn mitsuba_exr_reads_by_channel_name_and_matches_its_pfm() {
    // Mitsuba's PIZ-compressed EXR (channels stored B, G, R) and an exact crop
    // of the same render's PFM: columns 100..156, rows 30..46.
    let exr = read_image(&data("cornell_emitter_only_box.exr")).unwrap();
    let crop = read_image(&data("cornell_emitter_only_crop_x100_y30_56x16.pfm")).unwrap();
    assert_eq!(
        (exr.width(), exr.height(), crop.width(), crop.height()),
        (256, 256, 56, 16)
    );
    for y in 0..16 {
        for x in 0..56 {
            assert_eq!(
                exr.get(100 + x, 30 + y),
                crop.get(x, y),
                "pixel {x}, {y} of the crop"
            );
        }
    }
    assert_eq!(
        exr.get(105, 32),
        Vec3::new(2.860_624_6, 2.176_125_3, 1.050_711)
    );
    // The mean of Mitsuba's full PFM, computed independently.
    let expected = DVec3::new(
        0.106_451_992_475_058_43,
        0.080_979_832_938_965_05,
        0.039_099_837_748_437_95,
    );
    assert!((exr.mean() - expected).abs().max_element() < 1e-9);
}

#[test]
fn direct_lighting_reference_exr_has_the_published_mean_and_matches_its_pfm() {
    // Mitsuba's 256² EXR (shared with the pipeline tests) and the 8 × 8 block
    // means of its PFM twin: reducing the EXR the same way gives the same bits.
    let exr = read_image(&data("cornell_direct_box.exr")).unwrap();
    let reduced = read_image(&data("cornell_direct_box_8x8mean_32.pfm")).unwrap();
    assert_eq!(
        (exr.width(), exr.height(), reduced.width(), reduced.height()),
        (256, 256, 32, 32)
    );
    for by in 0..32 {
        for bx in 0..32 {
            let mut sum = DVec3::ZERO;
            for y in 8 * by..8 * by + 8 {
                for x in 8 * bx..8 * bx + 8 {
                    sum += exr.get(x, y).as_dvec3();
                }
            }
            assert_eq!(
                (sum / 64.0).as_vec3(),
                reduced.get(bx, by),
                "block {bx}, {by}"
            );
        }
    }
    let published = DVec3::new(0.16391, 0.11419, 0.05206);
    for mean in [exr.mean(), reduced.mean()] {
        assert!((mean - published).abs().max_element() < 1e-4, "{mean}");
    }
    // The red wall is on the left, the green one on the right.
    let column = |x| (0..32).map(|y| reduced.get(x, y)).sum::<Vec3>();
    assert!(column(0).x > 2.0 * column(0).y && column(31).y > 2.0 * column(31).x);
}

#[test]
fn grey_exr_reads_as_grey_and_missing_channels_are_named() {
    use exr::prelude::{AnyChannel, AnyChannels, FlatSamples, WritableImage};
    let dir = scratch("exr_channels");
    let write_channel = |name: &str, path: &Path| {
        let channel = AnyChannel::new(name, FlatSamples::F32(vec![0.25, 0.5, 0.75, 1.0]));
        let channels = AnyChannels::sort(std::iter::once(channel).collect());
        exr::image::Image::from_channels((2, 2), channels)
            .write()
            .to_file(path)
            .unwrap();
    };
    let grey = dir.join("grey.exr");
    write_channel("Y", &grey);
    assert_eq!(read_image(&grey).unwrap().get(1, 1), Vec3::ONE);
    let alpha = dir.join("alpha.exr");
    write_channel("A", &alpha);
    let message = read_image(&alpha).unwrap_err().to_string();
    assert!(
        message.contains("alpha.exr") && message.contains("no R, G, B") && message.contains('A'),
        "{message}"
    );
}

fn assert_malformed(path: &Path, format: ImageFormat) {
    match read_image(path) {
        Err(ImageError::Malformed {
            path: p,
            format: f,
            reason,
        }) => {
            assert_eq!((p.as_path(), f), (path, format), "{reason}");
            let message = read_image(path).unwrap_err().to_string();
            assert!(
                message.contains(path.file_name().unwrap().to_str().unwrap()),
                "{message}"
            );
        }
        other => panic!("{} read as {other:?}", path.display()),
    }
}

#[test]
fn truncated_or_garbage_exr_is_an_error() {
    let dir = scratch("bad_exr");
    let good = fs::read(data("cornell_emitter_only_box.exr")).unwrap();
    for len in [0, 3, 4, 8, 100, 330, 400, good.len() / 2, good.len() - 1] {
        let path = dir.join(format!("truncated_{len}.exr"));
        fs::write(&path, &good[..len]).unwrap();
        assert_malformed(&path, ImageFormat::Exr);
    }
    let mut values = Values(6);
    let garbage: Vec<u8> = (0..4096).map(|_| values.next_u64() as u8).collect();
    let path = dir.join("garbage.exr");
    fs::write(&path, &garbage).unwrap();
    assert_malformed(&path, ImageFormat::Exr);
    // A forged data window of 100000² pixels is refused before any allocation.
    let mut forged = good.clone();
    let key = b"dataWindow\0box2i\0";
    let at = forged.windows(key.len()).position(|w| w == key).unwrap() + key.len() + 4;
    for corner in [at + 8, at + 12] {
        forged[corner..corner + 4].copy_from_slice(&100_000i32.to_le_bytes());
    }
    let path = dir.join("forged.exr");
    fs::write(&path, &forged).unwrap();
    assert_malformed(&path, ImageFormat::Exr);
    // A valid header with garbage pixel data may decode or fail, but never panics.
    let mut corrupt = good.clone();
    for b in &mut corrupt[400..] {
        *b = values.next_u64() as u8;
    }
    let path = dir.join("corrupt.exr");
    fs::write(&path, &corrupt).unwrap();
    let _ = read_image(&path);
}

#[test]
fn truncated_or_malformed_pfm_is_an_error() {
    let dir = scratch("bad_pfm");
    let good = fs::read(data("cornell_emitter_only_crop_x100_y30_56x16.pfm")).unwrap();
    let mut cases: Vec<(String, Vec<u8>)> = [0, 1, 2, 5, 12, 13, 14, good.len() - 1]
        .into_iter()
        .map(|len| (format!("truncated_{len}"), good[..len].to_vec()))
        .collect();
    let mut longer = good.clone();
    longer.push(0);
    cases.push(("longer".into(), longer));
    for (name, header) in [
        ("magic", "P6\n1 1\n-1.0\n"),
        ("width", "PF\nabc 1\n-1.0\n"),
        ("negative", "PF\n-1 1\n-1.0\n"),
        ("zero", "PF\n0 1\n-1.0\n"),
        ("scale", "PF\n1 1\n0\n"),
        ("nan_scale", "PF\n1 1\nnan\n"),
        ("glued", "PF1 1\n-1.0\n"),
        ("huge", "PF\n4294967295 4294967295\n-1.0\n"),
    ] {
        let mut bytes = header.as_bytes().to_vec();
        bytes.extend_from_slice(&[0; 12]);
        cases.push((name.into(), bytes));
    }
    for (name, bytes) in cases {
        let path = dir.join(format!("{name}.pfm"));
        fs::write(&path, &bytes).unwrap();
        assert_malformed(&path, ImageFormat::Pfm);
    }
}

#[test]
fn garbage_png_and_hdr_are_errors() {
    let dir = scratch("bad_codecs");
    for (name, format) in [("bad.png", ImageFormat::Png), ("bad.hdr", ImageFormat::Hdr)] {
        let path = dir.join(name);
        fs::write(&path, b"not an image at all").unwrap();
        assert_malformed(&path, format);
    }
}

#[test]
fn unknown_extensions_missing_files_and_empty_images_are_errors() {
    let dir = scratch("errors");
    let image = test_image();
    for name in ["image.jpg", "image"] {
        let path = dir.join(name);
        let error = write_image(&path, &image, &WriteOptions::default()).unwrap_err();
        assert!(matches!(error, ImageError::UnknownFormat { .. }));
        assert!(
            error.to_string().contains(".exr, .pfm, .hdr, .png"),
            "{error}"
        );
        assert!(matches!(
            read_image(&path),
            Err(ImageError::UnknownFormat { .. })
        ));
    }
    assert_eq!(
        ImageFormat::from_path(Path::new("a/B.EXR")),
        Some(ImageFormat::Exr)
    );
    let missing = dir.join("missing.exr");
    let error = read_image(&missing).unwrap_err();
    assert!(matches!(error, ImageError::Io { .. }) && error.to_string().contains("missing.exr"));
    let error = write_image(
        &dir.join("no/such/dir/x.pfm"),
        &image,
        &WriteOptions::default(),
    );
    assert!(matches!(error, Err(ImageError::Io { .. })));
    let error = write_image(
        &dir.join("empty.png"),
        &Image::new(0, 3),
        &WriteOptions::default(),
    );
    assert!(matches!(error, Err(ImageError::Encode { .. })));
}

#[test]
fn writes_replace_files_atomically_and_leave_no_temporary_files() {
    let dir = scratch("atomic");
    let path = dir.join("image.pfm");
    fs::write(&path, b"old").unwrap();
    for format in ["image.pfm", "image.exr", "image.hdr", "image.png"] {
        write_image(&dir.join(format), &test_image(), &WriteOptions::default()).unwrap();
    }
    assert_eq!(read_image(&path).unwrap(), test_image());
    let mut names: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["image.exr", "image.hdr", "image.pfm", "image.png"]);
}
