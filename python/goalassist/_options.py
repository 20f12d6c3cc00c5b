"""Option blocks and messages that the commands of every application share: an output
folder refused before any work, library messages spelled as the options a user typed,
plurals, and the subject's body options."""

from __future__ import annotations


def writable_out(out, command: str):
    """Refuse an output folder that cannot be written, before any work starts."""
    import os
    import tempfile
    from pathlib import Path

    path = Path(out)
    try:
        if path.exists() and not path.is_dir():
            raise OSError(f"{path} exists and is not a folder")
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=path, prefix=".write-test-")
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise SystemExit(f"goalassist {command}: error: --out {out} is not writable ({e.strerror or e})") from None
    return path


#: How library argument names are spelled as options, unless a command says otherwise.
CLI_NAMES = {"body_mass": "--body-mass", "height": "--height", "distance": "--distances", "temperature": "--temperature"}


def cli_names(error: Exception, options: dict | None = None) -> str:
    """A library message with its argument names spelled as this command's options
    (`options` overrides or adds to `CLI_NAMES`)."""
    text = str(error)
    for name, option in {**CLI_NAMES, **(options or {})}.items():
        if text.startswith(name + " ") or text.startswith(name + ":"):
            return option + text[len(name) :]
    return text


def plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def body_options(parser) -> None:
    """``--body-mass`` and ``--height``, defaulting to `Subject`'s."""
    from .subject import BODY_MASS_RANGE, HEIGHT_RANGE, Subject

    person, m, h = Subject(), BODY_MASS_RANGE, HEIGHT_RANGE
    parser.add_argument("--body-mass", type=float, default=person.body_mass, help=f"kg, {m[0]:g}-{m[1]:g} (default {person.body_mass:g})")
    parser.add_argument("--height", type=float, default=person.height, help=f"m, {h[0]:g}-{h[1]:g} (default {person.height:g})")
