"""Cross toolchains for the portable-FMU tests: where they are, skip marks that name the missing
Debian package, and the C master (master.c) built for win64, aarch64 and this host.

`.ci/run` installs the packages; a machine without them skips these tests and says what to install.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import fmpy
import pytest

HERE = Path(__file__).parent
FMI_HEADERS = Path(fmpy.__file__).parent / "c-code"
AARCH64_SYSROOT = Path("/usr/aarch64-linux-gnu")


def _tool(*candidates: str) -> str | None:
    for name in candidates:
        path = shutil.which(name)
        if path is not None:
            return path
    return None


MINGW_CC = _tool("x86_64-w64-mingw32-gcc")
MINGW_OBJDUMP = _tool("x86_64-w64-mingw32-objdump")
# Debian's wine64 package without its recommended `wine` wrapper has the loader only under /usr/lib/wine.
WINE = _tool("wine64", "wine", "/usr/lib/wine/wine64")
WINESERVER = _tool("wineserver", "/usr/lib/wine/wineserver64", "/usr/lib/wine/wineserver")
AARCH64_CC = _tool("aarch64-linux-gnu-gcc")
QEMU_AARCH64 = _tool("qemu-aarch64")

_INSTALL = "(.ci/run installs it: apt-get install --no-install-recommends {})"

needs_mingw = pytest.mark.skipif(
    MINGW_CC is None or MINGW_OBJDUMP is None,
    reason="x86_64-w64-mingw32-gcc/objdump not installed " + _INSTALL.format("gcc-mingw-w64-x86-64"),
)
needs_wine = pytest.mark.skipif(
    MINGW_CC is None or WINE is None or WINESERVER is None,
    reason="mingw-w64 or wine64 not installed " + _INSTALL.format("gcc-mingw-w64-x86-64 wine64"),
)
needs_aarch64 = pytest.mark.skipif(
    AARCH64_CC is None or QEMU_AARCH64 is None or not (AARCH64_SYSROOT / "include" / "stdio.h").is_file(),
    reason="aarch64 cross compiler, its C library or qemu-aarch64 not installed "
    + _INSTALL.format("gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user"),
)


def compile_master(cc: str, out: Path, libs: tuple[str, ...], flags: tuple[str, ...] = ()) -> Path:
    """master.c built by `cc` (gcc, x86_64-w64-mingw32-gcc or aarch64-linux-gnu-gcc) into `out`."""
    command = [cc, "-O1", "-Wall", "-Wextra", f"-I{FMI_HEADERS}", *flags, str(HERE / "master.c"), "-o", str(out), *libs]
    subprocess.run(command, check=True)
    return out


def win64_master(out: Path) -> Path:
    # statically linked like the DLL, so the master needs nothing but what wine provides
    return compile_master(MINGW_CC, out, ("-static", "-static-libgcc", "-lm"))


def aarch64_master(out: Path) -> Path:
    return compile_master(AARCH64_CC, out, ("-ldl", "-lm"))


class Wine:
    """A temporary WINEPREFIX; `run` starts a Windows program in it. `close` stops its wineserver and
    removes the prefix (about 700 MB)."""

    def __init__(self, prefix: Path):
        self.prefix = prefix
        # no Mono or Gecko install prompts when the prefix is made; no debug chatter
        self.env = {**os.environ, "WINEPREFIX": str(prefix), "WINEDEBUG": "-all", "WINEDLLOVERRIDES": "mscoree,mshtml="}
        self.env.pop("DISPLAY", None)

    def run(self, args: list[str], cwd: Path, timeout_s: float = 300.0) -> subprocess.CompletedProcess:
        """Run `args` (the .exe first; paths relative to `cwd`, which Windows reads as they are)."""
        return subprocess.run([WINE, *args], cwd=cwd, env=self.env, capture_output=True, text=True,
                              timeout=timeout_s)

    def close(self) -> None:
        subprocess.run([WINESERVER, "-k"], env=self.env, capture_output=True)
        shutil.rmtree(self.prefix, ignore_errors=True)
