"""vita: reliable traversability estimation from a single RGB image, from Python.

The C++ templates of include/vita/ bound once (python/src/): every function and policy here runs
the one C++ implementation. Tensors are torch.Tensor (autograd flows through the losses and
strategies); arrays for the geometry are numpy.ndarray. See docs/python.md.
"""
import sys as _sys

import torch as _torch  # noqa: F401  (registers torch.Tensor's type before the extension casts to it)

from . import _vita
from ._vita import *  # noqa: F401,F403  (the error classes, __version__)
from ._vita import fusion, geometry, loss, metrics, nn, strategy, synth, uncertainty
from . import autograd

if hasattr(_vita, "_data"):  # built with OpenCV
    from . import data

__version__ = _vita.__version__

# `import vita.loss` and `from vita.strategy import wta` work like a package's modules.
for _module in (loss, strategy, strategy.schedule, uncertainty, fusion, metrics, geometry, synth, nn):
    _sys.modules[_module.__name__] = _module
del _module

ViTA = nn.ViTA
