"""The assist loop on Lab Streaming Layer streams, an application of the library:
`AssistLoop` (``goalassist run``), its `Recorder` (HDF5, read back by
`goalassist.recordings`) and the hardware stand-in `WearerStreamer` (``goalassist
stream-wearer``). Needs ``pylsl`` (its wheel ships liblsl) and ``h5py``.
"""

from .loop import AssistLoop, LoopConfig
from .safety import P_MIN, Limits, SampleGuard, safe_command
from .recorder import FLUSH_EVERY, Recorder
from .wearer_stream import WearerStreamConfig, WearerStreamer

__all__ = ["AssistLoop", "FLUSH_EVERY", "Limits", "LoopConfig", "P_MIN", "Recorder", "SampleGuard", "WearerStreamConfig", "WearerStreamer", "safe_command"]
