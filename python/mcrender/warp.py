"""The warps of ``sampling::warp`` over numpy arrays, by the names
``mcrender warp --list`` prints.

>>> import numpy as np
>>> from mcrender import warp
>>> u = np.random.default_rng(0).random((1000, 2))
>>> w = warp.sample("cosine", u)                 # (1000, 3) unit directions
>>> p = warp.pdf("cosine", w)                    # cos θ / π at each
>>> np.allclose(warp.invert("cosine", w), u, atol=1e-5)
True

Directions are ``(n, 3)`` arrays in the local frame (``z`` the normal),
points of the plane ``(n, 2)``; ``u`` is ``(n, 2)`` in ``[0, 1)²``. Keyword
parameters (``exponent=``, ``cos_max=``, vertices ``a=``, ``b=``, ``c=``, …)
default to the values of the command line's pictures; :func:`params` lists
each warp's.
"""

from ._mcrender import warp_invert as _invert
from ._mcrender import warp_list as _list
from ._mcrender import warp_pdf as _pdf
from ._mcrender import warp_sample as _sample

__all__ = ["describe", "domain", "invert", "names", "params", "pdf", "sample"]

_WARPS = {name: (description, domain, tuple(params)) for name, description, domain, params in _list()}


def names():
    """Every warp's name, in the command line's order."""
    return list(_WARPS)


def describe(name):
    """The one-line description ``mcrender warp --list`` gives ``name``."""
    return _entry(name)[0]


def domain(name):
    """Where ``name``'s samples lie: ``'sphere'``, ``'hemisphere'``,
    ``'disk'`` or ``'square'`` (the domain to give :func:`mcrender.gof.chi2`)."""
    return _entry(name)[1]


def params(name):
    """The keyword parameters ``name`` takes."""
    return _entry(name)[2]


def sample(name, u, **params):
    """The warp ``name`` of each row of the ``(n, 2)`` array ``u``: an
    ``(n, 3)`` float32 array of directions, or ``(n, 2)`` of points."""
    return _sample(name, u, params)


def pdf(name, points, **params):
    """The density ``name`` samples ``points`` with (solid angle for
    directions, area in the plane; 0 where it cannot go), float64."""
    return _pdf(name, points, params)


def invert(name, points, **params):
    """The ``(n, 2)`` points of the unit square whose samples ``points``
    are (``blinn-phong`` has no inverse)."""
    return _invert(name, points, params)


def _entry(name):
    try:
        return _WARPS[name]
    except KeyError:
        # The same message as sample() and the command line.
        _sample(name, [[0.5, 0.5]], {})
        raise
