"""The χ² goodness-of-fit test of ``sampling::gof`` on your own warp.

The crate's harness — the same stream of unit-square points, grid,
adaptive quadrature of the pdf, pooling of small cells, p-value and
normalisation check as the crate's own warp tests — runs on two Python
functions, each vectorised over a numpy array::

    import numpy as np
    from mcrender import gof

    def my_cosine(u):                    # (n, 2) in [0, 1)² -> (n, 3)
        r, phi = np.sqrt(u[:, 0]), 2 * np.pi * u[:, 1]
        return np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(1 - u[:, 0])], axis=1)

    def my_pdf(w):                       # (m, 3) -> (m,) densities
        return np.maximum(w[:, 2], 0) / np.pi

    result = gof.chi2(my_cosine, my_pdf, domain="hemisphere")
    assert result.passed, result.verdict
"""

from ._mcrender import chi2 as _chi2

__all__ = ["DOMAINS", "chi2"]

#: The domains a warp can be tested on, with the shape of their points.
DOMAINS = {"hemisphere": 3, "sphere": 3, "disk": 2, "square": 2}


def chi2(sample_fn, pdf_fn, domain="hemisphere", n=1_000_000, bins=None, seed=0, alpha=0.01):
    """Test that ``sample_fn`` samples the density ``pdf_fn`` claims.

    ``sample_fn(u)`` maps an ``(n, 2)`` float64 array of points of the unit
    square to ``(n, 3)`` unit directions (``hemisphere``, ``sphere``) or
    ``(n, 2)`` points (``disk``: the unit disk in ``[-1, 1]²``; ``square``:
    ``[0, 1]²``); it is called once. ``pdf_fn(points)`` maps an ``(m, 3)`` or
    ``(m, 2)`` array to ``m`` densities (solid angle or area, 0 where the
    warp cannot go, finite and ≥ 0), called once per level of the
    quadrature. ``bins`` is ``(columns, rows)``: ``φ`` by ``cos θ`` for
    directions (``hemisphere`` adds the lower half as one more cell), ``x``
    by ``y`` in the plane; about 800 cells by default.

    Returns a :class:`mcrender.Chi2Result`: ``p_value``, ``statistic``,
    ``dof``, ``passed`` and its ``verdict`` at significance ``alpha``, the
    ``integral`` of the pdf, the ``observed`` and ``expected`` counts per cell
    (arrays of shape ``(rows, columns)``), and the crate's ``summary``. A
    warp passes with no invalid sample, a pdf integrating to 1 within 10⁻³,
    and ``p ≥ alpha``.
    """
    return _chi2(sample_fn, pdf_fn, domain, n, None if bins is None else tuple(bins), seed, alpha)
