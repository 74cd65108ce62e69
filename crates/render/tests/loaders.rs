//! The scene loaders (Mitsuba XML, OBJ/MTL, PLY, orbiter, built-in Cornell
//! box) against the reference scenes, every kind of bad input, and validation.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use render::bsdf::{Bsdf, Diffuse, Material, Phong};
use render::light::{Light, PointLight};
use render::scene::{
    FilterDescription, FovAxis, Geometry, IntegratorKind, LoadError, SceneDescription, cornell,
    mitsuba, obj, orbiter, ply, transform, validate,
};
use render::shape::{Disk, Parallelogram, Shape, Sphere, TriangleMesh};
use sampling::SamplerKind;

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

/// Writes `contents` to a file in Cargo's scratch directory for these tests.
fn scratch(name: &str, contents: &[u8]) -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("loaders")
        .join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, contents).unwrap();
    path
}

fn load_cornell(overrides: &[(&str, &str)]) -> SceneDescription {
    let overrides: Vec<_> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    mitsuba::load(&data("cornell-box/scene.xml"), &overrides).unwrap()
}

fn from_xml(text: &str) -> Result<SceneDescription, LoadError> {
    mitsuba::load_str(text, &data("cornell-box"), "test.xml", &[])
}

fn row_major(m: [f32; 16]) -> Mat4 {
    Mat4::from_cols_array(&m).transpose()
}

fn assert_close(a: Vec3, b: Vec3, what: &str) {
    assert!((a - b).abs().max_element() <= 1e-5, "{what}: {a} vs {b}");
}

/// Each triangle's corners as (position, normal or zero).
fn corners(mesh: &TriangleMesh) -> Vec<[(Vec3, Vec3); 3]> {
    let normal = |i: u32| mesh.normals.as_ref().map_or(Vec3::ZERO, |n| n[i as usize]);
    mesh.indices
        .iter()
        .map(|t| t.map(|i| (mesh.positions[i as usize], normal(i))))
        .collect()
}

fn assert_same_triangles(a: &TriangleMesh, b: &TriangleMesh, what: &str) {
    let (a, b) = (corners(a), corners(b));
    assert_eq!(a.len(), b.len(), "{what}: triangle count");
    for (ta, tb) in a.iter().zip(&b) {
        for (ca, cb) in ta.iter().zip(tb) {
            assert_close(ca.0, cb.0, what);
            assert_close(ca.1, cb.1, what);
        }
    }
}

fn assert_same_scene(a: &SceneDescription, b: &SceneDescription) {
    assert_eq!(a.camera, b.camera);
    assert_eq!(a.film, b.film);
    assert_eq!(a.spp, b.spp);
    assert_eq!(a.integrator, b.integrator);
    assert_eq!(a.materials, b.materials);
    assert_eq!(a.shapes, b.shapes);
    assert_eq!(a.emitters, b.emitters);
}

// ----- Mitsuba XML -----

#[test]
fn cornell_xml_has_the_reference_camera_shapes_and_materials() {
    let scene = load_cornell(&[]);
    #[rustfmt::skip]
    let to_world = row_major([-1.0, 0.0, 0.0, 0.0, 0.0, 0.99999994, 0.0, 0.0, 0.0, 0.0, -0.99999994, 3.9, 0.0, 0.0, 0.0, 1.0]);
    assert_eq!(scene.camera.to_world, to_world);
    assert_eq!(scene.camera.fov_degrees, 39.3077);
    assert_eq!(scene.camera.fov_axis, FovAxis::Smaller);
    assert_eq!(
        (scene.camera.near_clip, scene.camera.far_clip),
        (0.001, 100.0)
    );
    assert_eq!((scene.film.width, scene.film.height), (256, 256));
    assert_eq!(scene.film.filter, FilterDescription::Box);
    assert_eq!(scene.spp, 64);
    assert_eq!(scene.integrator.kind, IntegratorKind::Path);
    assert_eq!(
        (scene.integrator.max_depth, scene.integrator.rr_depth),
        (2, 5)
    );

    assert_eq!(scene.shapes.len(), 8);
    let names: Vec<_> = scene.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["white", "green", "red"]);
    let white = Vec3::new(0.885809, 0.698859, 0.666422);
    assert_eq!(
        scene.materials[0].material.front(),
        &Bsdf::Diffuse(Diffuse::new(white))
    );
    assert!(scene.materials.iter().all(|m| !m.material.is_two_sided()));
    let lights: Vec<_> = scene
        .shapes
        .iter()
        .filter(|s| s.emission.is_some())
        .collect();
    assert_eq!(lights.len(), 1);
    assert_eq!(lights[0].name, "light");
    assert_eq!(lights[0].material, 0);
    assert_eq!(
        lights[0].emission,
        Some(Vec3::new(18.387, 13.9873, 6.75357))
    );
    assert!(scene.emitters.is_empty());
}

#[test]
fn built_in_cornell_box_equals_the_reference_file() {
    let built_in = cornell::cornell_box();
    assert_eq!(built_in.source, cornell::SOURCE);
    assert_same_scene(&built_in, &load_cornell(&[]));
}

#[test]
fn obj_meshes_match_the_rectangles_and_cubes() {
    let analytic = load_cornell(&[]);
    let meshes = mitsuba::load(&data("cornell-box/scene_obj.xml"), &[]).unwrap();
    assert_eq!(analytic.shapes.len(), meshes.shapes.len());
    for (a, m) in analytic.shapes.iter().zip(&meshes.shapes) {
        assert_eq!(
            (&a.name, a.material, a.emission),
            (&m.name, m.material, m.emission)
        );
        let Geometry::Mesh(mesh) = &m.geometry else {
            panic!("{} is not a mesh", m.name)
        };
        match &a.geometry {
            Geometry::Shape(Shape::Parallelogram(Parallelogram {
                corner,
                edge_u,
                edge_v,
            })) => {
                let quad = [
                    *corner,
                    corner + edge_u,
                    corner + edge_u + edge_v,
                    corner + edge_v,
                ];
                assert_eq!(mesh.positions.len(), 4, "{}", a.name);
                for p in &mesh.positions {
                    let nearest = quad.iter().map(|q| q.distance(*p)).fold(f32::MAX, f32::min);
                    assert!(nearest < 1e-5, "{}: vertex {p} is no corner", a.name);
                }
                let front = edge_u.cross(*edge_v).normalize();
                for [(p0, n0), (p1, _), (p2, _)] in corners(mesh) {
                    assert!(
                        (p1 - p0).cross(p2 - p0).dot(front) > 0.0,
                        "{}: winding",
                        a.name
                    );
                    assert_close(n0, front, &a.name);
                }
            }
            Geometry::Mesh(cube) => assert_same_triangles(cube, mesh, &a.name),
            other => panic!("unexpected {other:?}"),
        }
    }
}

#[test]
fn ply_meshes_equal_obj_meshes() {
    for name in [
        "back",
        "ceiling",
        "floor",
        "green-wall",
        "large-box",
        "light",
        "red-wall",
        "small-box",
    ] {
        let from_ply = ply::load(&data(&format!("cornell-box/meshes/{name}.ply"))).unwrap();
        let (from_obj, _) =
            obj::load_mesh(&data(&format!("cornell-box/meshes/{name}.obj"))).unwrap();
        assert_same_triangles(&from_ply, &from_obj, name);
    }
}

#[test]
fn defaults_and_overrides() {
    let overridden = load_cornell(&[("spp", "16"), ("res", "32"), ("rfilter", "gaussian")]);
    assert_eq!(overridden.spp, 16);
    assert_eq!((overridden.film.width, overridden.film.height), (32, 32));
    assert_eq!(
        overridden.film.filter,
        FilterDescription::Gaussian { stddev: 0.5 }
    );

    // An undeclared override is fine when used, an error when not (as in Mitsuba).
    let xml = r#"<scene version="3.0.0"><shape type="sphere"><float name="radius" value="$r"/></shape></scene>"#;
    let with = |k: &str| vec![(k.to_string(), "2".to_string())];
    let scene = mitsuba::load_str(xml, Path::new(""), "o.xml", &with("r")).unwrap();
    assert!(matches!(
        scene.shapes[0].geometry,
        Geometry::Shape(Shape::Sphere(Sphere { radius: 2.0, .. }))
    ));
    let err = mitsuba::load_str(
        xml,
        Path::new(""),
        "o.xml",
        &[with("r"), with("unused")].concat(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("\"unused\""), "{err}");
}

#[test]
fn transform_operations_compose_in_file_order() {
    let scene = from_xml(
        r#"<scene version="3.0">
            <shape type="sphere"><transform name="to_world">
                <translate x="1"/> <rotate y="1" angle="90"/> <scale value="2"/>
            </transform></shape>
            <shape type="sphere"><transform name="to_world">
                <matrix value="1 0 0 5, 0 1 0 6, 0 0 1 7, 0 0 0 1"/>
            </transform></shape>
        </scene>"#,
    )
    .unwrap();
    // S · R_y(90°) · T(1, 0, 0) takes the origin to 2 · R_y(90°) (1, 0, 0) = (0, 0, −2).
    let Geometry::Shape(Shape::Sphere(Sphere { center, radius })) = scene.shapes[0].geometry else {
        panic!()
    };
    assert_close(center, Vec3::new(0.0, 0.0, -2.0), "centre");
    assert!((radius - 2.0).abs() < 1e-6);
    assert!(matches!(
        scene.shapes[1].geometry,
        Geometry::Shape(Shape::Sphere(Sphere {
            center: Vec3 {
                x: 5.0,
                y: 6.0,
                z: 7.0
            },
            ..
        }))
    ));
}

/// Mitsuba's sampler types map to ours (docs/samplers.md).
#[test]
fn sampler_types_map_to_ours() {
    for (ty, kind) in [
        ("independent", SamplerKind::Independent),
        ("stratified", SamplerKind::Stratified),
        ("multijitter", SamplerKind::Stratified),
        ("ldsampler", SamplerKind::Sobol),
    ] {
        let xml = format!(
            "<scene version=\"3.0.0\"><sensor type=\"perspective\"><sampler type=\"{ty}\">\
             <integer name=\"sample_count\" value=\"16\"/></sampler></sensor></scene>"
        );
        let scene = from_xml(&xml).unwrap();
        assert_eq!((scene.sampler, scene.spp), (kind, 16), "{ty}");
    }
    let none = from_xml("<scene version=\"3.0.0\"></scene>").unwrap();
    assert_eq!(none.sampler, SamplerKind::Independent);
}

#[test]
fn sphere_light_scene_with_lookat_and_nested_bsdfs() {
    let scene = mitsuba::load(&data("sphere-light/scene.xml"), &[]).unwrap();
    let expected = transform::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y).unwrap();
    assert_eq!(scene.camera.to_world, expected);
    assert_eq!(
        (scene.camera.fov_degrees, scene.camera.fov_axis),
        (2.0, FovAxis::X)
    );
    assert_eq!((scene.film.width, scene.spp), (33, 1024));
    let names: Vec<_> = scene.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["plane.bsdf", "light.bsdf"]);
    assert_eq!(
        scene.shapes[1].geometry,
        Geometry::Shape(Shape::Sphere(Sphere {
            center: Vec3::new(0.0, 0.0, 2.0),
            radius: 0.5
        }))
    );
    assert_eq!(scene.shapes[1].emission, Some(Vec3::splat(10.0)));
    let Geometry::Mesh(plane) = &scene.shapes[0].geometry else {
        panic!()
    };
    assert_eq!(plane.normals.as_deref(), Some(&[Vec3::Z; 4][..]));
}

#[test]
fn phong_twosided_disk_ply_point_light_and_direct_integrator() {
    let scene = from_xml(
        r#"<scene version="3.0.0">
            <integrator type="direct">
                <integer name="emitter_samples" value="2"/>
                <integer name="bsdf_samples" value="0"/>
                <string name="strategy" value="mis"/>
            </integrator>
            <bsdf type="twosided" id="shiny">
                <bsdf type="phong">
                    <rgb name="diffuse_reflectance" value="0.5, 0.4, 0.3"/>
                    <float name="specular_reflectance" value="0.25"/>
                    <float name="exponent" value="12"/>
                </bsdf>
            </bsdf>
            <shape type="disk">
                <transform name="to_world"><scale value="3"/></transform>
                <ref id="shiny"/>
            </shape>
            <shape type="ply" id="box">
                <string name="filename" value="meshes/small-box.ply"/>
                <boolean name="face_normals" value="true"/>
            </shape>
            <emitter type="point">
                <point name="position" value="0, 4, 0"/>
                <rgb name="intensity" value="5"/>
            </emitter>
        </scene>"#,
    )
    .unwrap();
    let integrator = &scene.integrator;
    assert_eq!(integrator.kind, IntegratorKind::Direct);
    assert_eq!(
        (integrator.emitter_samples, integrator.bsdf_samples),
        (2, 0)
    );
    assert_eq!(integrator.strategy.as_deref(), Some("mis"));
    assert_eq!(scene.materials.len(), 2);
    assert!(scene.materials[0].material.is_two_sided());
    assert_eq!(
        scene.materials[0].material.front(),
        &Bsdf::Phong(Phong::new(
            Vec3::new(0.5, 0.4, 0.3),
            Vec3::splat(0.25),
            12.0
        ))
    );
    assert_eq!(
        scene.materials[1].material.front(),
        &Bsdf::Diffuse(Diffuse::new(Vec3::splat(0.5)))
    );
    assert_eq!(
        scene.shapes[0].geometry,
        Geometry::Shape(Shape::Disk(Disk {
            center: Vec3::ZERO,
            axis_u: 3.0 * Vec3::X,
            axis_v: 3.0 * Vec3::Y
        }))
    );
    assert_eq!((scene.shapes[0].material, scene.shapes[1].material), (0, 1));
    let Geometry::Mesh(mesh) = &scene.shapes[1].geometry else {
        panic!()
    };
    assert!(mesh.normals.is_none());
    assert_eq!(
        scene.emitters,
        [Light::Point(PointLight {
            position: 4.0 * Vec3::Y,
            intensity: Vec3::splat(5.0)
        })]
    );
    assert_eq!(
        scene.film.filter,
        FilterDescription::Gaussian { stddev: 0.5 }
    );
}

#[test]
fn meshes_without_normals_get_smooth_ones_unless_face_normals() {
    let dir = scratch(
        "flat/quad.obj",
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    );
    let dir = dir.parent().unwrap();
    let xml = |face_normals: &str| {
        format!(
            r#"<scene version="3.0.0"><shape type="obj">
                <string name="filename" value="quad.obj"/>
                <boolean name="face_normals" value="{face_normals}"/>
            </shape></scene>"#
        )
    };
    let normals = |face_normals| {
        let scene = mitsuba::load_str(&xml(face_normals), dir, "q.xml", &[]).unwrap();
        let Geometry::Mesh(mesh) = &scene.shapes[0].geometry else {
            panic!()
        };
        mesh.normals.clone()
    };
    assert_eq!(normals("false"), Some(vec![Vec3::Z; 4]));
    assert_eq!(normals("true"), None);
}

#[test]
fn every_bad_xml_input_names_its_line() {
    let scene = |body: &str| format!("<scene version=\"3.0.0\">\n{body}\n</scene>");
    let shape = |body: &str| scene(&format!("<shape type=\"sphere\">\n{body}\n</shape>"));
    let sensor = |body: &str| scene(&format!("<sensor type=\"perspective\">\n{body}\n</sensor>"));
    let deep = shape(&format!(
        "{}{}",
        "<bsdf type=\"twosided\">\n".repeat(20),
        "</bsdf>".repeat(20)
    ));
    #[rustfmt::skip]
    let cases: Vec<(&str, String, u32, &str)> = vec![
        ("invalid XML", scene("<shape type=\"sphere\">"), 3, "invalid XML"),
        ("future version", "<scene version=\"4.0.0\">\n</scene>".into(), 1, "version \"4.0.0\" is not supported"),
        ("too old a version", "<scene version=\"0.3.0\">\n</scene>".into(), 1, "not supported (Mitsuba 0.4 to 3.x)"),
        ("truncated XML", format!("<scene version=\"3.0.0\">\n{}<shape type=\"sphere\"/>\n<shape type=\"sphere\">\n<float name=\"radius\"", "<!-- -->\n".repeat(10)), 14, "the file ends"),
        ("foreign namespace", scene("<x:shape xmlns:x=\"http://example.com\" type=\"sphere\"/>"), 2, "XML namespace"),
        ("foreign attribute", scene("<shape xmlns:x=\"http://example.com\" x:type=\"sphere\"/>"), 2, "another XML namespace"),
        ("twosided in twosided", scene("<bsdf type=\"twosided\">\n<bsdf type=\"twosided\"><bsdf type=\"diffuse\"/></bsdf>\n</bsdf>"), 3, "cannot hold another two-sided"),
        ("three sides", scene("<bsdf type=\"twosided\">\n<bsdf type=\"diffuse\"/><bsdf type=\"diffuse\"/><bsdf type=\"diffuse\"/>\n</bsdf>"), 2, "one or two nested"),
        ("texture", scene("<texture type=\"checkerboard\"/>"), 2, "unknown <texture> type \"checkerboard\""),
        ("reference cycle", scene("<bsdf type=\"twosided\" id=\"a\"><ref id=\"b\"/></bsdf>\n<bsdf type=\"twosided\" id=\"b\"><ref id=\"a\"/></bsdf>"), 2, "makes a cycle"),
        ("missing include", scene("<include filename=\"nowhere.xml\"/>"), 2, "cannot read"),
        ("decreasing wavelengths", shape("<emitter type=\"area\">\n<spectrum name=\"radiance\" value=\"700:1, 400:2\"/>\n</emitter>"), 4, "wavelengths must increase"),
        ("fov and focal length", sensor("<float name=\"fov\" value=\"30\"/>\n<string name=\"focal_length\" value=\"35mm\"/>"), 2, "not both"),
        ("bad focal length", sensor("<string name=\"focal_length\" value=\"long\"/>"), 2, "focal_length \"long\""),
        ("alias of nothing", scene("<alias id=\"a\" as=\"b\"/>"), 2, "no object with id \"a\""),
        ("missing version", "<scene>\n</scene>".into(), 1, "missing attribute \"version\""),
        ("wrong root", "<shape type=\"sphere\"/>".into(), 1, "root element"),
        ("unknown plugin type", scene("<shape type=\"torus\"/>"), 2, "unknown <shape> type \"torus\""),
        ("unknown bsdf type", scene("<bsdf type=\"plastic\"/>"), 2, "unknown <bsdf> type"),
        ("unknown integrator", scene("<integrator type=\"bdpt\"/>"), 2, "unknown <integrator> type"),
        ("unknown rfilter", sensor("<film type=\"hdrfilm\"><rfilter type=\"sinc\"/></film>"), 3, "unknown <rfilter>"),
        ("unknown parameter", shape("<float name=\"radios\" value=\"1\"/>"), 3, "takes no parameter \"radios\""),
        ("parameter of another integrator", scene("<integrator type=\"direct\">\n<integer name=\"max_depth\" value=\"3\"/>\n</integrator>"), 3, "max_depth"),
        ("unknown tag", scene("<camera/>"), 2, "unknown element <camera>"),
        ("unknown tag in plugin", shape("<colour name=\"x\" value=\"1\"/>"), 3, "unknown element <colour>"),
        ("misplaced plugin", scene("<film type=\"hdrfilm\"/>"), 2, "must be nested in a <sensor>"),
        ("misplaced nested plugin", shape("<film type=\"hdrfilm\"/>"), 3, "cannot be nested"),
        ("unexpected text", shape("radius 2"), 2, "unexpected text"),
        ("unknown attribute", sensor("<float name=\"fov\" value=\"40\" unit=\"deg\"/>"), 3, "unexpected attribute \"unit\""),
        ("wrong value type", sensor("<string name=\"fov\" value=\"45\"/>"), 3, "must be a <float>"),
        ("integer for a boolean", scene("<integrator type=\"path\">\n<integer name=\"hide_emitters\" value=\"1\"/>\n</integrator>"), 3, "must be a <boolean>"),
        ("unparsable number", sensor("<float name=\"fov\" value=\"4five\"/>"), 3, "cannot parse \"4five\""),
        ("orthogonal sampler", sensor("<sampler type=\"orthogonal\"/>"), 3, "unknown <sampler> type \"orthogonal\" (supported: independent, stratified, multijitter, ldsampler)"),
        ("unparsable integer", sensor("<sampler type=\"independent\">\n<integer name=\"sample_count\" value=\"1.5\"/>\n</sampler>"), 4, "as an integer"),
        ("NaN", sensor("<float name=\"fov\" value=\"nan\"/>"), 3, "not a finite number"),
        ("infinity in a colour", shape("<bsdf type=\"diffuse\">\n<rgb name=\"reflectance\" value=\"1, inf, 0\"/>\n</bsdf>"), 4, "not a finite number"),
        ("two numbers for rgb", shape("<bsdf type=\"diffuse\">\n<rgb name=\"reflectance\" value=\"1, 0\"/>\n</bsdf>"), 4, "1 or 3 numbers"),
        ("bad boolean", shape("<boolean name=\"flip_normals\" value=\"yes\"/>"), 3, "not true or false"),
        ("bad keyword", sensor("<string name=\"fov_axis\" value=\"z\"/>"), 3, "not one of x, y"),
        ("out-of-range integer", sensor("<sampler type=\"independent\">\n<integer name=\"sample_count\" value=\"-1\"/>\n</sampler>"), 4, "out of range"),
        ("zero film side", sensor("<film type=\"hdrfilm\">\n<integer name=\"width\" value=\"0\"/>\n</film>"), 3, "not in 1..=65536"),
        ("missing type", scene("<shape/>"), 2, "missing attribute \"type\""),
        ("missing value", sensor("<float name=\"fov\"/>"), 3, "missing attribute \"value\""),
        ("missing name", sensor("<float value=\"3\"/>"), 3, "missing attribute \"name\""),
        ("missing filename", scene("<shape type=\"obj\"/>"), 2, "filename"),
        ("missing point component", shape("<point name=\"center\" x=\"1\" y=\"2\"/>"), 3, "missing attribute \"z\""),
        ("value mixed with x", shape("<point name=\"center\" value=\"1 2 3\" x=\"1\"/>"), 3, "cannot mix"),
        ("unknown id", shape("<ref id=\"nope\"/>"), 3, "no object with id \"nope\""),
        ("reference to a shape", scene("<shape type=\"sphere\" id=\"s\"/>\n<shape type=\"sphere\"><ref id=\"s\"/></shape>"), 3, "is a <shape>"),
        ("duplicate id", scene("<bsdf type=\"diffuse\" id=\"a\"/>\n<bsdf type=\"diffuse\" id=\"a\"/>"), 3, "already used"),
        ("duplicate parameter", shape("<float name=\"radius\" value=\"1\"/>\n<float name=\"radius\" value=\"2\"/>"), 4, "a second value"),
        ("two bsdfs", shape("<bsdf type=\"diffuse\"/>\n<bsdf type=\"diffuse\"/>"), 4, "a second <bsdf>"),
        ("bsdf and ref", scene("<bsdf type=\"diffuse\" id=\"w\"/>\n<shape type=\"sphere\"><bsdf type=\"diffuse\"/>\n<ref id=\"w\"/></shape>"), 4, "a second <bsdf>"),
        ("twosided without bsdf", scene("<bsdf type=\"twosided\"/>"), 2, "needs one or two nested"),
        ("second sensor", scene("<sensor type=\"perspective\"/>\n<sensor type=\"perspective\"/>"), 3, "a second <sensor>"),
        ("undefined parameter", sensor("<sampler type=\"independent\">\n<integer name=\"sample_count\" value=\"$nope\"/>\n</sampler>"), 4, "undefined parameter $nope"),
        ("bare dollar", sensor("<float name=\"fov\" value=\"$\"/>"), 3, "'$'"),
        ("duplicate default", "<scene version=\"3.0.0\">\n<default name=\"a\" value=\"1\"/>\n<default name=\"a\" value=\"2\"/>\n</scene>".into(), 3, "declared twice"),
        ("singular transform", shape("<transform name=\"to_world\">\n<scale value=\"0\"/>\n</transform>"), 3, "singular"),
        ("projective matrix", shape("<transform name=\"to_world\">\n<matrix value=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1\"/>\n</transform>"), 3, "last row"),
        ("short matrix", shape("<transform name=\"to_world\">\n<matrix value=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0\"/>\n</transform>"), 4, "found 15"),
        ("degenerate lookat", sensor("<transform name=\"to_world\">\n<lookat origin=\"1 1 1\" target=\"1 1 1\"/>\n</transform>"), 4, "origin equals target"),
        ("zero rotation axis", shape("<transform name=\"to_world\">\n<rotate angle=\"30\"/>\n</transform>"), 4, "axis is zero"),
        ("not a transform operation", shape("<transform name=\"to_world\">\n<shear value=\"1\"/>\n</transform>"), 4, "not a transform operation"),
        ("non-uniform sphere", shape("<transform name=\"to_world\">\n<scale x=\"2\"/>\n</transform>"), 2, "scale uniformly"),
        ("area emitter at top level", scene("<emitter type=\"area\"/>"), 2, "nested in a <shape>"),
        ("point emitter in a shape", shape("<emitter type=\"point\"/>"), 3, "only an area emitter"),
        ("position and to_world", scene("<emitter type=\"point\">\n<point name=\"position\" value=\"0\"/>\n<transform name=\"to_world\"/>\n</emitter>"), 2, "not both"),
        ("missing mesh file", scene("<shape type=\"obj\">\n<string name=\"filename\" value=\"meshes/missing.obj\"/>\n</shape>"), 2, "missing.obj"),
        ("too deeply nested", deep, 18, "nested more than 16"),
    ];
    for (what, xml, line, fragment) in cases {
        let err = mitsuba::load_str(&xml, &data("cornell-box"), "bad.xml", &[])
            .err()
            .unwrap_or_else(|| panic!("{what}: loaded"));
        let message = err.to_string();
        assert!(
            err.location.starts_with(&format!("bad.xml:{line}")),
            "{what}: {message}"
        );
        assert!(message.contains(fragment), "{what}: {message}");
    }
}

/// Writes `files` (name, text) into a fresh scratch folder `folder` and
/// loads the first as a Mitsuba scene.
fn load_files(folder: &str, files: &[(&str, &str)]) -> Result<SceneDescription, LoadError> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("loaders")
        .join(folder);
    let _ = std::fs::remove_dir_all(&dir);
    for (name, text) in files {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }
    mitsuba::load(&dir.join(files[0].0), &[])
}

/// A quad facing +z, the mesh of the include tests.
const QUAD_OBJ: &str = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n";

#[test]
fn includes_paths_forward_references_and_aliases() {
    // As Mitsuba's cbox-rgb.xml: the shapes (in an included file) refer to
    // an emitter declared after them at the top level; the bsdf is an alias,
    // the mesh is found through <path>, a nested include inherits defaults.
    let scene = load_files(
        "includes",
        &[
            (
                "main.xml",
                r#"<scene version="3.0.0">
    <default name="res" value="32"/>
    <path value="assets"/>
    <include filename="fragments/base.xml"/>
    <include filename="fragments/shapes.xml"/>
    <emitter type="area" id="lamp">
        <rgb name="radiance" value="1, 2, 3"/>
    </emitter>
    <emitter type="area" id="unused"/>
</scene>"#,
            ),
            (
                "fragments/base.xml",
                r#"<scene version="3.0.0">
    <sensor type="perspective"><float name="fov" value="30"/>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/></film>
    </sensor>
    <bsdf type="diffuse" id="grey"><rgb name="reflectance" value="0.25"/></bsdf>
    <alias id="grey" as="other-name"/>
</scene>"#,
            ),
            (
                "fragments/shapes.xml",
                r#"<scene version="3.0.0">
    <shape type="obj">
        <string name="filename" value="quad.obj"/>
        <ref name="bsdf" id="other-name"/>
        <ref id="lamp"/>
    </shape>
    <include filename="more.xml"/>
</scene>"#,
            ),
            (
                "fragments/more.xml",
                r#"<shape type="sphere"><ref id="grey"/><float name="radius" value="0.5"/></shape>"#,
            ),
            ("assets/quad.obj", QUAD_OBJ),
        ],
    )
    .unwrap();
    assert_eq!((scene.film.width, scene.film.height), (32, 32));
    assert_eq!(scene.shapes.len(), 2);
    assert_eq!(scene.shapes[0].emission, Some(Vec3::new(1.0, 2.0, 3.0)));
    assert_eq!(scene.shapes[1].emission, None);
    assert_eq!(scene.shapes[0].material, scene.shapes[1].material);
    assert_eq!(scene.materials.len(), 1);
    assert_eq!(
        scene.materials[0].material,
        Material::one_sided(Bsdf::Diffuse(Diffuse::new(Vec3::splat(0.25))))
    );
    // The unreferenced area emitter is ignored, with a warning naming it.
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(
        scene.warnings[0].contains("main.xml:9") && scene.warnings[0].contains("ignored"),
        "{:?}",
        scene.warnings
    );
    // Includes that recurse stop at Mitsuba's depth, naming the include.
    let err = load_files(
        "recursive",
        &[(
            "main.xml",
            r#"<scene version="3.0.0"><include filename="main.xml"/></scene>"#,
        )],
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("nested more than 15 deep"),
        "{err}"
    );
}

#[test]
fn old_scene_versions_are_upgraded_with_one_warning() {
    // Mitsuba 0.5 names: camelCase, <lookAt>, ldrfilm, srgb, blackbody,
    // diffuseReflectance, an .spd spectrum.
    let scene = load_files(
        "upgrade",
        &[
            (
                "old.xml",
                r##"<scene version="0.5.0">
    <integrator type="path"><integer name="maxDepth" value="3"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/><string name="fovAxis" value="y"/>
        <float name="focusDistance" value="4"/>
        <transform name="toWorld"><lookAt origin="0 0 5" target="0 0 0" up="0 1 0"/></transform>
        <sampler type="ldsampler"><integer name="sampleCount" value="8"/></sampler>
        <film type="ldrfilm">
            <integer name="width" value="40"/><integer name="height" value="20"/>
            <boolean name="banner" value="false"/><float name="exposure" value="1"/>
            <string name="fileFormat" value="png"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="red"><srgb name="diffuseReflectance" value="#ff8000"/></bsdf>
    <bsdf type="diffuse" id="spd"><spectrum name="reflectance" filename="flat.spd"/></bsdf>
    <shape type="sphere">
        <ref id="red"/>
        <emitter type="area"><blackbody name="radiance" temperature="6500K" scale="1e-4"/></emitter>
    </shape>
    <shape type="obj">
        <string name="filename" value="quad.obj"/><boolean name="faceNormals" value="true"/>
        <ref id="spd"/>
    </shape>
</scene>"##,
            ),
            ("flat.spd", "# a flat spectrum\n400 0.5\n700 0.5\n"),
            ("quad.obj", QUAD_OBJ),
        ],
    )
    .unwrap();
    assert_eq!(scene.integrator.max_depth, 3);
    assert_eq!((scene.spp, scene.sampler), (8, SamplerKind::Sobol));
    assert_eq!((scene.film.width, scene.film.height), (40, 20));
    assert_eq!(scene.camera.fov_axis, FovAxis::Y);
    assert_eq!(
        scene.camera.to_world.w_axis.truncate(),
        Vec3::new(0.0, 0.0, 5.0)
    );
    let Bsdf::Diffuse(red) = scene.materials[0].material.front() else {
        panic!()
    };
    // #ff8000 through the exact sRGB curve: 1, 0.2158605, 0.
    assert_close(
        red.reflectance.constant().unwrap(),
        Vec3::new(1.0, 0.215_860_5, 0.0),
        "srgb",
    );
    let Bsdf::Diffuse(flat) = scene.materials[1].material.front() else {
        panic!()
    };
    // Mitsuba 3.9.1's colour of "400:0.5, 700:0.5" as a reflectance.
    assert_close(
        flat.reflectance.constant().unwrap(),
        Vec3::new(0.497671, 0.499878, 0.497455),
        "spd",
    );
    let blackbody = scene.shapes[0].emission.unwrap();
    assert!(blackbody.min_element() > 0.0, "{blackbody}");
    let Geometry::Mesh(quad) = &scene.shapes[1].geometry else {
        panic!()
    };
    assert!(quad.normals.is_none());
    // One warning for the version, one for the film's output options.
    assert_eq!(scene.warnings.len(), 2, "{:?}", scene.warnings);
    assert!(
        scene.warnings[0].contains("version 0.5.0 upgraded"),
        "{:?}",
        scene.warnings
    );
    assert!(
        scene.warnings[1].contains("banner") && scene.warnings[1].contains("file_format"),
        "{:?}",
        scene.warnings
    );
    // The same names in a version 3 file are unknown parameters.
    let err = from_xml(
        r#"<scene version="3.0.0"><integrator type="path"><integer name="maxDepth" value="3"/></integrator></scene>"#,
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("takes no parameter \"maxDepth\""),
        "{err}"
    );
}

#[test]
fn spectra_become_rgb_as_in_mitsuba() {
    let emitted = |value: &str| {
        let xml = format!(
            r#"<scene version="3.0.0"><shape type="sphere"><emitter type="area">{value}</emitter></shape></scene>"#
        );
        from_xml(&xml).unwrap().shapes[0].emission.unwrap()
    };
    // Mitsuba 3.9.1's RGB variants: a uniform emitted spectrum is purple-ish
    // (its colour in spectral mode), a float is grey, an rgb is as given.
    assert_close(
        emitted(r#"<spectrum name="radiance" value="1"/>"#),
        Vec3::new(1.20479, 0.948291, 0.908916),
        "uniform spectrum",
    );
    assert_close(
        emitted(r#"<spectrum name="radiance" value="360:1, 830:1"/>"#),
        Vec3::new(1.20488, 0.948228, 0.909267),
        "flat sampled spectrum",
    );
    assert_eq!(
        emitted(r#"<float name="radiance" value="2"/>"#),
        Vec3::splat(2.0)
    );
    assert_eq!(
        emitted(r#"<rgb name="radiance" value="2, 3, 4"/>"#),
        Vec3::new(2.0, 3.0, 4.0)
    );
}

#[test]
fn spot_and_directional_emitters() {
    let scene = from_xml(
        r#"<scene version="3.0.0">
        <shape type="sphere"/>
        <emitter type="spot">
            <rgb name="intensity" value="1, 2, 3"/>
            <float name="cutoff_angle" value="40"/>
            <transform name="to_world"><lookat origin="0 4 0" target="0 0 0" up="0 0 1"/></transform>
        </emitter>
        <emitter type="directional">
            <vector name="direction" value="0 0 -2"/>
            <spectrum name="irradiance" value="2"/>
        </emitter>
        </scene>"#,
    )
    .unwrap();
    let Light::Spot(spot) = scene.emitters[0] else {
        panic!("{:?}", scene.emitters[0])
    };
    assert_close(spot.position, Vec3::new(0.0, 4.0, 0.0), "spot position");
    assert_close(spot.axis, Vec3::NEG_Y, "spot axis");
    assert!((spot.cutoff_angle.to_degrees() - 40.0).abs() < 1e-4);
    // Mitsuba's default beam: 3/4 of the cutoff.
    assert!((spot.beam_width.to_degrees() - 30.0).abs() < 1e-4);
    let Light::Directional(sun) = scene.emitters[1] else {
        panic!("{:?}", scene.emitters[1])
    };
    assert_eq!(sun.direction, Vec3::NEG_Z);
    // An emitted uniform spectrum: Mitsuba's colour of a flat spectrum.
    assert_close(
        sun.irradiance,
        Vec3::new(1.20479, 0.948291, 0.908916) * 2.0,
        "irradiance",
    );
    let err = from_xml(
        r#"<scene version="3.0.0"><emitter type="directional"><vector name="direction" value="0 0 1"/><transform name="to_world"/></emitter></scene>"#,
    )
    .unwrap_err();
    assert!(err.to_string().contains("not both"), "{err}");
}

#[test]
fn cylinders_and_the_default_bsdf_of_emitters() {
    let scene = from_xml(
        r#"<scene version="3.0.0">
        <shape type="cylinder">
            <point name="p0" x="1" y="0" z="0"/><point name="p1" x="1" y="0" z="2"/>
            <float name="radius" value="0.5"/>
            <transform name="to_world"><scale value="2"/><translate y="1"/></transform>
            <emitter type="area"><rgb name="radiance" value="1"/></emitter>
        </shape>
        <shape type="cylinder"/>
        </scene>"#,
    )
    .unwrap();
    let Geometry::Shape(Shape::Cylinder(c)) = scene.shapes[0].geometry else {
        panic!("{:?}", scene.shapes[0].geometry)
    };
    // p0, p1 and the radius in object space, through to_world (scale, then translate).
    assert_close(c.base, Vec3::new(2.0, 1.0, 0.0), "base");
    assert_close(c.axis, Vec3::new(0.0, 0.0, 4.0), "axis");
    assert!((c.radius() - 1.0).abs() < 1e-6);
    let Geometry::Shape(Shape::Cylinder(unit)) = scene.shapes[1].geometry else {
        panic!()
    };
    assert_eq!(
        (unit.base, unit.axis, unit.radius()),
        (Vec3::ZERO, Vec3::Z, 1.0)
    );
    // As Mitsuba's Shape: an emitter without a bsdf reflects nothing, any
    // other shape gets diffuse 0.5.
    let black = Material::one_sided(Bsdf::Diffuse(Diffuse::new(Vec3::ZERO)));
    let grey = Material::one_sided(Bsdf::Diffuse(Diffuse::new(Vec3::splat(0.5))));
    assert_eq!(scene.materials[scene.shapes[0].material].material, black);
    assert_eq!(scene.materials[scene.shapes[1].material].material, grey);
    // What cannot be a circular cylinder stops the load at its line.
    for (shape, message) in [
        (r#"<float name="radius" value="-1"/>"#, "radius -1"),
        (r#"<point name="p1" x="0" y="0" z="0"/>"#, "no length"),
        (
            r#"<transform name="to_world"><scale x="1" y="2" z="1"/></transform>"#,
            "may only rotate, translate and scale",
        ),
    ] {
        let err = from_xml(&format!(
            "<scene version=\"3.0.0\">\n<shape type=\"cylinder\">{shape}</shape></scene>"
        ))
        .unwrap_err()
        .to_string();
        assert!(err.contains(":2:") && err.contains(message), "{err}");
    }
}

#[test]
fn the_default_field_of_view_is_a_50mm_lens_on_the_diagonal() {
    let camera = |sensor: &str, width: u32, height: u32| {
        let xml = format!(
            r#"<scene version="3.0.0"><sensor type="perspective">{sensor}<film type="hdrfilm">
            <integer name="width" value="{width}"/><integer name="height" value="{height}"/></film>
            </sensor></scene>"#
        );
        let scene = from_xml(&xml).unwrap();
        let tan = render::camera::tan_half_fov(
            scene.camera.fov_degrees,
            scene.camera.fov_axis,
            width as f32,
            height as f32,
        );
        (2.0 * tan.x.atan()).to_degrees()
    };
    // Mitsuba 3.9.1's horizontal fields of view (parse_fov).
    for (sensor, width, height, expected) in [
        ("", 100, 100, 34.022_057),
        ("", 768, 576, 38.184_84),
        ("", 100, 300, 15.581_788),
        (
            r#"<string name="focal_length" value="35mm"/>"#,
            768,
            576,
            52.622_543,
        ),
        // fov_axis is ignored with a focal length, as in Mitsuba.
        (
            r#"<string name="fov_axis" value="y"/>"#,
            100,
            100,
            34.022_057,
        ),
        (
            r#"<float name="fov" value="40"/><string name="fov_axis" value="y"/>"#,
            200,
            100,
            72.104_774,
        ),
    ] {
        let x_fov = camera(sensor, width, height);
        assert!(
            (x_fov - expected).abs() < 2e-4,
            "{sensor} {width}×{height}: {x_fov}° vs {expected}°"
        );
    }
}

#[test]
fn huge_documents_are_refused() {
    let many = format!(
        "<scene version=\"3.0.0\">{}</scene>",
        "<a/>".repeat(1 << 20)
    );
    let err = mitsuba::load_str(&many, Path::new(""), "many.xml", &[]).unwrap_err();
    assert!(err.to_string().contains("XML nodes"), "{err}");
    let large = " ".repeat(mitsuba::MAX_FILE_BYTES + 1);
    let err = mitsuba::load_str(&large, Path::new(""), "large.xml", &[]).unwrap_err();
    assert!(err.to_string().contains("larger than"), "{err}");
}

// ----- OBJ -----

#[test]
fn obj_scene_with_ke_has_an_emitter_and_phong() {
    let scene = obj::load_scene(&data("obj/lit.obj"), None).unwrap();
    assert_eq!(scene.shapes.len(), 2);
    let (lamp, floor) = (&scene.shapes[0], &scene.shapes[1]);
    assert_eq!((lamp.name.as_str(), floor.name.as_str()), ("lamp", "floor"));
    assert_eq!(lamp.emission, Some(Vec3::splat(10.0)));
    assert_eq!(floor.emission, None);
    let Geometry::Mesh(quad) = &lamp.geometry else {
        panic!()
    };
    // The quad (negative indices) becomes a fan of two triangles facing down.
    assert_eq!(quad.indices.len(), 2);
    assert!(quad.normals.is_none());
    for [(p0, _), (p1, _), (p2, _)] in corners(quad) {
        assert!((p1 - p0).cross(p2 - p0).y < 0.0);
    }
    let Geometry::Mesh(triangle) = &floor.geometry else {
        panic!()
    };
    assert_eq!(triangle.normals.as_deref(), Some(&[Vec3::Y; 3][..]));
    assert_eq!(
        scene.materials[floor.material].material.front(),
        &Bsdf::Phong(Phong::new(Vec3::new(0.4, 0.3, 0.2), Vec3::splat(0.3), 50.0))
    );
    assert_eq!(
        scene.materials[lamp.material].material.front(),
        &Bsdf::Diffuse(Diffuse::new(Vec3::splat(0.5)))
    );

    // The automatic camera looks down −z at the box's centre from in front of it.
    let camera = scene.camera;
    let origin = camera.to_world.transform_point3(Vec3::ZERO);
    assert_close(origin * Vec3::new(1.0, 1.0, 0.0), Vec3::Y, "camera x, y");
    assert!(origin.z > 1.0 && camera.near_clip < origin.z - 1.0);
    assert_eq!(camera.to_world.transform_vector3(Vec3::Z), Vec3::NEG_Z);
    assert_eq!(
        (camera.fov_degrees, camera.fov_axis),
        (45.0, FovAxis::Smaller)
    );
    assert_eq!(
        (scene.film.width, scene.film.height, scene.spp),
        (512, 512, 64)
    );

    let mut cleaned = scene.clone();
    assert_eq!(
        validate::validate_and_clean(&mut cleaned)
            .unwrap()
            .degenerate_triangles_removed,
        0
    );
}

#[test]
fn obj_errors_name_the_file_and_line() {
    #[rustfmt::skip]
    let cases: [(&str, &str, Option<u32>, &str); 9] = [
        ("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", Some(3), "NaN or infinite"),
        ("inf.obj", "v 0 0 0\nvn 0 0 1e39\nv 1 0 0\nf 1//1 2//1 3//1\n", Some(2), "NaN or infinite"),
        ("short.obj", "v 0 0 0\nv 1 0\n", Some(2), "a 'v' line with 2 numbers"),
        ("colour.obj", "v 0 0 0 1 1\n", Some(1), "a 'v' line with 5 numbers"),
        ("bad face.obj", "v 0 0 0\nf 1 x 1\n", Some(2), "face parse"),
        ("range.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\nv 1 1 0\n", Some(3), "v 7 but the file has 3"),
        ("zero.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 0 1 2\n", Some(4), "index 0"),
        ("relative.obj", "v 0 0 0\nvt 0 0\nf 1/1 1/-2 1/1\n", Some(3), "relative vt index -2"),
        ("mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 2\n", None, "some faces have normals"),
    ];
    for (name, text, line, fragment) in cases {
        let path = scratch(name, text.as_bytes());
        let err = obj::load(&path).unwrap_err();
        let expected = match line {
            Some(line) => format!("{}:{line}", path.display()),
            None => path.display().to_string(),
        };
        assert_eq!(err.location, expected, "{name}: {err}");
        assert!(err.message.contains(fragment), "{name}: {err}");
    }
}

#[test]
fn obj_files_as_exporters_write_them() {
    // A BOM before the first statement of both files, Kd + Ks > 1 (Blender),
    // glass and a mirror by illum, opacity and texture maps, a two-vertex
    // face, an unknown usemtl, a line that is no MTL statement, and an
    // object that collapses to degenerate triangles.
    let mtl = "\u{feff}newmtl glossy\nKd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nNs 50\nKa 1 1 1\nillum 2\n\
               newmtl glass\nKd 0.1 0.1 0.1\nNi 1.5\nTf 1 1 1\nillum 7\nd 0.5\nmap_Kd wood.png\n\
               newmtl lamp\nKe 5 5 5\nKd 0 0 0\nthis is not mtl\nnewmtl plain\nKd 0.5 0.5 0.5\n";
    scratch("exporters/scene.mtl", mtl.as_bytes());
    let obj_text = "\u{feff}mtllib scene.mtl\n\
        v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 2 0\nv 0 2 1\nv 1 2 0\n\
        usemtl glossy\nf 1 3 2\nf 1 4 3\n\
        usemtl glass\nf 1 2 5\n\
        usemtl lamp\nf 5 6 7\n\
        usemtl nosuch\nf 1 2\nf 2 3 4\n\
        o collapsed\nusemtl plain\nf 1 1 2\n";
    let path = scratch("exporters/scene.obj", obj_text.as_bytes());
    let loaded = render::load::load_scene(Some(&path), &[], None).unwrap();
    let scene = &loaded.scene;
    let front = |name: &str| {
        *scene
            .materials
            .iter()
            .find(|m| m.name == name)
            .unwrap_or_else(|| panic!("no {name}"))
            .material
            .front()
    };
    // Kd + Ks = 1.3: both scaled by 1/1.3.
    assert_eq!(
        front("glossy"),
        Bsdf::Phong(Phong::new(
            Vec3::splat(0.8 / 1.3),
            Vec3::splat(0.5 / 1.3),
            50.0
        ))
    );
    assert_eq!(
        front("glass"),
        Bsdf::Diffuse(Diffuse::new(Vec3::splat(0.1)))
    );
    let mtl_path = path.with_file_name("scene.mtl").display().to_string();
    let obj_path = path.display().to_string();
    let expected: [(&str, &[&str]); 6] = [
        (
            &format!("{obj_path}:17:"),
            &["skipped 1 face of fewer than 3 vertices"],
        ),
        (
            &format!("{mtl_path}:17:"),
            &["1 line that is no MTL statement"],
        ),
        (
            &format!("{obj_path}:16:"),
            &["usemtl \"nosuch\"", "default diffuse"],
        ),
        (
            &format!("{mtl_path}:1:"),
            &["material \"glossy\"", "Kd + Ks reaches 1.3"],
        ),
        (
            &format!("{mtl_path}:7:"),
            &[
                "material \"glass\"",
                "illum 7 (glass, Ni 1.5, Tf 1 1 1)",
                "d 0.5",
                "map_Kd wood.png",
            ],
        ),
        (
            "shape \"collapsed\"",
            &["no triangle of non-zero area", "dropped"],
        ),
    ];
    assert_eq!(
        scene.warnings.len(),
        expected.len(),
        "{:#?}",
        scene.warnings
    );
    for (warning, (start, fragments)) in scene.warnings.iter().zip(expected) {
        assert!(warning.contains(start), "{warning} (expected {start})");
        for fragment in fragments {
            assert!(
                warning.contains(fragment),
                "{warning} (expected {fragment})"
            );
        }
    }
    // The faces: 2 glossy, 1 glass, the lamp, 1 default (the 2-vertex face is gone).
    assert_eq!(scene.shapes.len(), 4);
    assert!(
        scene
            .shapes
            .iter()
            .any(|s| s.emission == Some(Vec3::splat(5.0)))
    );
}

#[test]
fn mtl_errors_name_the_file_and_line_and_a_single_number_is_grey() {
    let err = obj::load(&scratch("mtl/uses.obj", b"mtllib nowhere.mtl\nv 0 0 0\n")).unwrap_err();
    assert!(err.location.ends_with("nowhere.mtl"), "{err}");
    for (i, (text, fragment)) in [
        ("Kd 1 1", "1 or 3 numbers"),
        ("Ke 1 inf 1", "NaN"),
        ("Ns x", "parse"),
    ]
    .into_iter()
    .enumerate()
    {
        let mtl = scratch(
            &format!("mtl/bad{i}.mtl"),
            format!("newmtl a\n{text}\n").as_bytes(),
        );
        let obj = format!("mtllib bad{i}.mtl\n");
        let err = obj::load(&scratch(&format!("mtl/bad{i}.obj"), obj.as_bytes())).unwrap_err();
        assert_eq!(err.location, format!("{}:2", mtl.display()), "{err}");
        assert!(err.message.contains(fragment), "{err}");
    }
    scratch("mtl/grey.mtl", b"newmtl a\nKd 0.25\n");
    let file = obj::load(&scratch("mtl/grey.obj", b"mtllib grey.mtl\n")).unwrap();
    assert_eq!(file.materials[0].diffuse, Some([0.25; 3]));
}

// ----- PLY -----

const QUAD_HEADER: &str = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
    element face 1\nproperty list uchar int vertex_index\nend_header\n";

const SQUARE: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
];

fn ascii_ply(header: &str, body: &str) -> Vec<u8> {
    format!("ply\nformat ascii 1.0\n{header}{body}").into_bytes()
}

/// A binary PLY of four vertices and one face.
fn binary_ply(points: [[f32; 3]; 4], face: &[i32], big_endian: bool) -> Vec<u8> {
    let order = if big_endian { "big" } else { "little" };
    let mut bytes = format!("ply\nformat binary_{order}_endian 1.0\n{QUAD_HEADER}").into_bytes();
    let float = |x: f32| {
        if big_endian {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    let int = |i: i32| {
        if big_endian {
            i.to_be_bytes()
        } else {
            i.to_le_bytes()
        }
    };
    bytes.extend(points.iter().flatten().flat_map(|&x| float(x)));
    bytes.push(face.len() as u8);
    bytes.extend(face.iter().flat_map(|&i| int(i)));
    bytes
}

#[test]
fn ply_ascii_and_big_endian_quads() {
    let ascii = ascii_ply(QUAD_HEADER, "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
    let binary = binary_ply(SQUARE, &[0, 1, 2, 3], true);
    for (name, bytes) in [("quad_ascii.ply", ascii), ("quad_be.ply", binary)] {
        let mesh = ply::load(&scratch(name, &bytes)).unwrap();
        assert_eq!(mesh.positions[2], Vec3::new(1.0, 1.0, 0.0), "{name}");
        assert_eq!(mesh.indices, [[0, 1, 2], [0, 2, 3]], "{name}");
        assert!(mesh.normals.is_none());
    }
}

#[test]
fn ply_errors_say_what_is_wrong() {
    let no_y = QUAD_HEADER.replace("property float y\n", "");
    let mut nan = SQUARE;
    nan[1][1] = f32::NAN;
    let cases = [
        (
            "noy.ply",
            ascii_ply(&no_y, "0 0\n1 0\n1 0\n0 0\n3 0 1 2\n"),
            "no number 'y'",
        ),
        (
            "range.ply",
            binary_ply(SQUARE, &[0, 1, 7], false),
            "refers to vertex 7",
        ),
        (
            "negative.ply",
            binary_ply(SQUARE, &[0, -1, 2], false),
            "non-negative",
        ),
        (
            "nan.ply",
            binary_ply(nan, &[0, 1, 2], false),
            "vertex 1: position",
        ),
        ("line.ply", binary_ply(SQUARE, &[0, 1], false), "at least 3"),
        (
            "truncated.ply",
            ascii_ply(QUAD_HEADER, "0 0 0\n"),
            "invalid PLY",
        ),
        (
            "nan_ascii.ply",
            ascii_ply(QUAD_HEADER, "0 0 0\n1 nan 0\n"),
            "invalid PLY",
        ),
    ];
    for (name, bytes, fragment) in cases {
        let err = ply::load(&scratch(name, &bytes)).unwrap_err();
        assert!(err.location.contains(name), "{name}: {err}");
        assert!(err.message.contains(fragment), "{name}: {err}");
    }
}

// ----- Orbiter -----

#[test]
fn orbiter_files_give_the_camera_position_and_direction() {
    let parse = |text: &str| orbiter::parse(text, Path::new("view.txt"));
    let camera = parse("c 1 2 3\np 0 0\nr 0 0\ns 5 1\nf 45 640 480\n").unwrap();
    assert_eq!(camera.window, Some((640, 480)));
    assert_eq!(
        (camera.camera.fov_degrees, camera.camera.fov_axis),
        (45.0, FovAxis::Y)
    );
    let m = camera.camera.to_world;
    assert_close(
        m.transform_point3(Vec3::ZERO),
        Vec3::new(1.0, 2.0, 8.0),
        "position",
    );
    assert_close(m.transform_vector3(Vec3::Z), Vec3::NEG_Z, "forward");
    assert_close(m.transform_vector3(Vec3::Y), Vec3::Y, "up");

    // Turned 90° about y: from −x, looking at the centre along +x, image right = +z.
    let m = parse("c 0 0 0\np 0 0\nr 0 90\ns 5 1\nf 45 64 64\n")
        .unwrap()
        .camera
        .to_world;
    assert_close(
        m.transform_point3(Vec3::ZERO),
        Vec3::new(-5.0, 0.0, 0.0),
        "position",
    );
    assert_close(m.transform_vector3(Vec3::Z), Vec3::X, "forward");
    assert_close(-m.transform_vector3(Vec3::X), Vec3::Z, "right");

    let errors = [
        ("c 0 0 0\nq 1 2\n", "view.txt:2", "unknown line 'q'"),
        ("c 0 0\n", "view.txt:1", "3 finite numbers"),
        ("c 0 0 0\nc 0 0 0\n", "view.txt:2", "a second"),
        (
            "c 0 0 0\np 0 0\nr 0 0\nf 45 64 64\n",
            "view.txt",
            "has no line 's size radius'",
        ),
        (
            "c 0 0 0\np 0 0\nr 0 0\ns 5 1\nf 45 6.5 4\n",
            "view.txt:5",
            "window size",
        ),
    ];
    for (text, location, fragment) in errors {
        let err = parse(text).unwrap_err();
        assert_eq!(err.location, location, "{err}");
        assert!(err.message.contains(fragment), "{err}");
    }
}

/// gKit's orbiter files of any angles give a to_world whose last row is
/// exactly 0 0 0 1 — the inverse of a 4×4 f32 matrix does not (the row of
/// `1.0000001` that refused the framework's own Cornell box), as the test
/// shows for the same files.
#[test]
fn orbiter_cameras_are_exactly_affine() {
    let mut inexact = 0;
    for i in 0..600 {
        let (rx, ry, size) = (
            -89.0 + 7.3 * (i % 25) as f32,
            13.7 * (i / 25) as f32,
            0.7 + 1.9 * (i % 7) as f32,
        );
        let (center, pan) = (Vec3::new(0.3, 1.1, -0.7), (0.1f32, -0.2f32));
        let text = format!(
            "c {} {} {}\np {} {}\nr {rx} {ry}\ns {size} 2\nf 45 64 48\n",
            center.x, center.y, center.z, pan.0, pan.1
        );
        let camera = orbiter::parse(&text, Path::new("view.txt")).unwrap().camera;
        assert_eq!(camera.to_world.row(3), glam::Vec4::W, "{text}");
        assert_eq!(validate::affine(camera.to_world), Ok(camera.to_world));
        let view = Mat4::from_translation(Vec3::new(-pan.0, -pan.1, -size))
            * Mat4::from_rotation_x(rx.to_radians())
            * Mat4::from_rotation_y(ry.to_radians())
            * Mat4::from_translation(-center);
        if view.inverse().row(3) != glam::Vec4::W {
            inexact += 1;
        }
    }
    assert!(inexact > 0, "no file shows the f32 inverse's rounding");
}

/// Older gKit files: `s size` alone (radius = size) and no `f` line (45°,
/// the scene's film); three numbers on `s` are still an error.
#[test]
fn older_orbiter_files_are_read() {
    let parse = |text: &str| orbiter::parse(text, Path::new("view.txt"));
    let old = parse("c 0 0 0\np 0 0\nr 0 0\ns 5\n").unwrap();
    assert_eq!(old.window, None);
    assert_eq!(old.camera.fov_degrees, 45.0);
    assert_eq!((old.camera.near_clip, old.camera.far_clip), (0.1, 10.0));
    let new = parse("c 0 0 0\np 0 0\nr 0 0\ns 5 5\nf 45 64 48\n").unwrap();
    assert_eq!(new.camera, old.camera);
    assert_eq!(new.window, Some((64, 48)));
    let err = parse("c 0 0 0\np 0 0\nr 0 0\ns 5 1 2\n").unwrap_err();
    assert_eq!(err.location, "view.txt:4", "{err}");
    assert!(err.message.contains("2 (or 1) finite numbers"), "{err}");
}

/// An affine matrix composed in f32 is accepted within rounding and returned
/// exactly affine; a real projective row, a non-finite entry or a singular
/// matrix are refused.
#[test]
fn affine_matrices_are_accepted_within_f32_rounding() {
    let mut rounded = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0));
    rounded.w_axis.w = 1.000_000_1;
    rounded.x_axis.w = -3e-7;
    let exact = validate::affine(rounded).unwrap();
    assert_eq!(exact.row(3), glam::Vec4::W);
    assert_eq!(exact.w_axis.truncate(), Vec3::new(1.0, 2.0, 3.0));
    let mut projective = Mat4::IDENTITY;
    projective.z_axis.w = 0.001;
    let mut scaled = Mat4::IDENTITY;
    scaled.w_axis.w = 1.01;
    for (m, fragment) in [
        (projective, "is not 0 0 0 1"),
        (scaled, "is not 0 0 0 1"),
        (Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)), "singular"),
        (
            Mat4::from_translation(Vec3::new(f32::NAN, 0.0, 0.0)),
            "non-finite",
        ),
    ] {
        let err = validate::affine(m).unwrap_err();
        assert!(err.contains(fragment), "{m}: {err}");
    }
}

// ----- Validation -----

#[test]
fn validation_accepts_the_cornell_box_and_removes_degenerate_triangles() {
    let mut scene = cornell::cornell_box();
    assert_eq!(
        validate::validate_and_clean(&mut scene)
            .unwrap()
            .degenerate_triangles_removed,
        0
    );
    let Geometry::Mesh(mesh) = &mut scene.shapes[6].geometry else {
        panic!()
    };
    mesh.positions.push(mesh.positions[0] * 2.0);
    mesh.normals.as_mut().unwrap().push(Vec3::Y);
    mesh.indices.extend([[0, 0, 1], [0, 24, 0]]);
    let report = validate::validate_and_clean(&mut scene).unwrap();
    assert_eq!(report.degenerate_triangles_removed, 2);
    let Geometry::Mesh(mesh) = &scene.shapes[6].geometry else {
        panic!()
    };
    assert_eq!(mesh.indices.len(), 12);
}

#[test]
fn validation_errors_name_the_element() {
    type Break = fn(&mut SceneDescription);
    #[rustfmt::skip]
    let cases: [(&str, Break, &str, &str); 15] = [
        ("zero width", |s| s.film.width = 0, "film", "width 0"),
        ("huge height", |s| s.film.height = 70_000, "film", "height 70000"),
        ("zero spp", |s| s.spp = 0, "sampler", "at least 1"),
        ("NaN fov", |s| s.camera.fov_degrees = f32::NAN, "camera", "fov"),
        ("NaN camera", |s| s.camera.to_world.w_axis.x = f32::NAN, "camera", "non-finite"),
        ("negative reflectance", |s| s.materials[1].material = Material::one_sided(Bsdf::Diffuse(Diffuse::new(Vec3::new(-0.1, 0.5, 0.5)))), "bsdf \"green\"", "[0, 1]"),
        ("kd + ks > 1", |s| s.materials[0].material = Material::one_sided(Bsdf::Phong(Phong::new(Vec3::splat(0.6), Vec3::splat(0.5), 10.0))), "bsdf \"white\"", "diffuse + specular"),
        ("NaN emission", |s| s.shapes[0].emission = Some(Vec3::NAN), "shape \"light\"", "emitted radiance"),
        ("material out of range", |s| s.shapes[2].material = 9, "shape \"ceiling\"", "out of range"),
        ("flat rectangle", |s| s.shapes[3].geometry = Geometry::Shape(Shape::Parallelogram(Parallelogram { corner: Vec3::ZERO, edge_u: Vec3::X, edge_v: Vec3::X })), "shape \"back\"", "flat"),
        ("zero radius", |s| s.shapes[3].geometry = Geometry::Shape(Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 0.0 })), "shape \"back\"", "radius"),
        ("index out of range", |s| if let Geometry::Mesh(m) = &mut s.shapes[7].geometry { m.indices[0] = [0, 1, 99] }, "shape \"large-box\"", "refers past"),
        ("NaN vertex", |s| if let Geometry::Mesh(m) = &mut s.shapes[7].geometry { m.positions[3] = Vec3::NAN }, "shape \"large-box\"", "vertex 3"),
        ("no emitter", |s| s.shapes[0].emission = None, "scene", "no emitter"),
        ("no shapes", |s| s.shapes.clear(), "scene", "no shapes"),
    ];
    for (what, break_it, element, fragment) in cases {
        let mut scene = cornell::cornell_box();
        break_it(&mut scene);
        let err = validate::validate_and_clean(&mut scene).unwrap_err();
        assert_eq!(
            err.location,
            format!("{}: {element}", cornell::SOURCE),
            "{what}: {err}"
        );
        assert!(err.message.contains(fragment), "{what}: {err}");
    }
}
