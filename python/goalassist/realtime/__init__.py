"""The assist loop on Lab Streaming Layer streams, an application of the library:
`AssistLoop` (``goalassist run``), its `Recorder` (HDF5, read back by
`goalassist.recordings`) and the hardware stand-in `WearerStreamer` (``goalassist
stream-wearer``). Needs ``pylsl`` (its wheel ships liblsl) and ``h5py``.
"""

#: Where each name lives. They load on first use (PEP 562), so that registering the commands
#: (``goalassist --help``) does not load the loop, its filters or the wearer.
_HOMES = {
    "loop": ("AssistLoop", "LoopConfig"),
    "recorder": ("FLUSH_EVERY", "Recorder"),
    "safety": ("P_MIN", "Limits", "SampleGuard", "safe_command"),
    "wearer_stream": ("WearerStreamConfig", "WearerStreamer"),
}
_HOME_OF = {name: module for module, names in _HOMES.items() for name in names}


def __getattr__(name: str):
    import importlib

    module = _HOME_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


__all__ = ["AssistLoop", "FLUSH_EVERY", "Limits", "LoopConfig", "P_MIN", "Recorder", "SampleGuard", "WearerStreamConfig", "WearerStreamer", "safe_command"]
