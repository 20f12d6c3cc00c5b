"""The assist loop on Lab Streaming Layer streams, an application of the library:
`AssistLoop` (``goalassist run``), its `Recorder` (HDF5, read back by
`goalassist.recordings`) and the hardware stand-in `WearerStreamer` (``goalassist
stream-wearer``). Needs ``pylsl`` (its wheel ships liblsl) and ``h5py``.
"""

from .._lazy import lazy_names

#: Where each name lives. They load on first use (PEP 562), so that registering the commands
#: (``goalassist --help``) does not load the loop, its filters or the wearer.
_HOMES = {
    "loop": ("AssistLoop", "LoopConfig"),
    "recorder": ("FLUSH_EVERY", "Recorder"),
    "safety": ("P_MIN", "Limits", "SampleGuard", "safe_command"),
    "wearer_stream": ("WearerStreamConfig", "WearerStreamer"),
}

__all__ = ["AssistLoop", "FLUSH_EVERY", "Limits", "LoopConfig", "P_MIN", "Recorder", "SampleGuard", "WearerStreamConfig", "WearerStreamer", "safe_command"]

__getattr__, __dir__ = lazy_names(__name__, _HOMES, __all__)
