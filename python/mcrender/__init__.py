"""mcrender in Python: scenes and their renders as numpy arrays, the
estimator lab, the warps of ``sampling::warp`` over arrays, and the χ²
goodness-of-fit harness of ``sampling::gof`` on your own Python functions.

>>> import mcrender
>>> scene = mcrender.load(None)                  # the built-in Cornell box
>>> result = scene.render(spp=4, seed=1)
>>> result.image.shape, result.image.dtype
((256, 256, 3), dtype('float32'))

Every option means what the command line's flag of the same name means
(``light_samples=4`` is ``--light-samples 4``), and every failure is an
:class:`Error` with the command line's one-line message. See
``docs/python.md`` for the reference.
"""

from ._mcrender import Chi2Result, Error, RenderResult, Scene, diff, load, read_image, write_image
from ._mcrender import compare as _compare
from . import gof, warp

__all__ = [
    "Chi2Result",
    "Comparison",
    "Error",
    "RenderResult",
    "Scene",
    "compare",
    "diff",
    "gof",
    "load",
    "read_image",
    "warp",
    "write_image",
]

__version__ = "0.1.0"


class Comparison:
    """What :func:`compare` measured, as ``mcrender compare``'s files hold it.

    ``table``: one dict per variant in the whole image — ``variant`` (its
    name), ``spp``, ``seconds``, ``rays``, ``rmse``, ``relmse``,
    ``mean_variance``, ``efficiency`` (1 / (relMSE · s)), ``relmse_vs_best``,
    ``efficiency_vs_best``, ``rmse_slope``, ``relmse_slope``, each figure's
    ``…_ci95`` (the half-width of its 95 % interval over the seeds, ``None``
    for one run) and ``heavy_tails`` — the rows of ``table.json``;
    ``regions``: the same for every region measured (``image`` first);
    ``markdown``: the tables as text; ``warnings``: the reference's noise and
    the heavy tails, in words; ``images``, ``variances``: each variant's
    ``H × W × 3`` image and variance of the mean (first seed); ``errors``:
    each variant's per-pixel relMSE (``H × W``); ``convergence``: each
    variant's error at 1, 2, 4, … spp with its slopes; ``reference``,
    ``reference_note`` and ``reference_info`` (its spp, seconds and own
    error when the lab rendered it): what the errors are measured against;
    ``budget``: the budget, in words.
    """

    def __init__(self, measured):
        self.table = measured["table"]
        self.regions = measured["regions"]
        self.markdown = measured["markdown"]
        self.warnings = measured["warnings"]
        self.images = measured["images"]
        self.variances = measured["variances"]
        self.errors = measured["errors"]
        self.convergence = measured["convergence"]
        self.reference = measured["reference"]
        self.reference_note = measured["reference_note"]
        self.reference_info = measured["reference_info"]
        self.budget = measured["budget"]

    def __repr__(self):
        return f"Comparison({self.budget}; {self.reference_note})\n{self.markdown}"

    def _repr_markdown_(self):
        return f"{self.budget}; {self.reference_note}\n\n{self.markdown}"


def compare(scene, variants, spp=None, time=None, reference=None, seed=0, threads=None,
            seeds=1, reference_spp=None, regions=None, exclude_emitters=False):
    """Render every variant of ``scene`` with the same seeds and budget and
    measure each against one reference, as ``mcrender compare`` does.

    ``variants`` maps a name to render options — the keywords of
    :meth:`Scene.render`, e.g. ``{"area": {"strategy": "light-area"},
    "mis": {"strategy": "mis", "light_samples": 2}}``; direct, path and
    ``ao`` variants alike. The budget is equal samples (``spp``, default the
    scene's) or equal time (``time`` seconds, ``spp`` then caps it).
    ``seeds=K`` renders each variant K times (seeds ``seed`` … ``seed+K−1``)
    and gives each figure a 95 % interval. ``reference`` is an image file, an
    array or a :class:`RenderResult`; without one the lab renders its own
    with an independent seed at 16× the budget (or ``reference_spp``) by the
    reference technique of what the variants estimate (``mis``, the path
    tracer's defaults, cosine-sampled AO). ``regions`` maps names to
    ``(x0, y0, x1, y1)`` pixel boxes measured as blocks of their own;
    ``exclude_emitters`` leaves out the pixels that see a light directly.
    Returns a :class:`Comparison`.
    """
    return Comparison(_compare(scene, dict(variants), spp, time, reference, seed, threads,
                               seeds, reference_spp, None if regions is None else dict(regions),
                               exclude_emitters))
