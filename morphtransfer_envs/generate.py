"""Write the generated target MJCF files, or check that they are up to date.

    python -m morphtransfer_envs.generate            # (re)write xml/
    python -m morphtransfer_envs.generate --check    # exit 1 if xml/ drifted
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from pathlib import Path

import mujoco

from morphtransfer_envs.morphologies import GENERATORS

#: The repository's committed ``xml/`` folder (present in a source checkout).
REPO_XML_DIR = Path(__file__).resolve().parent.parent / "xml"
#: Where generated files go when the package is installed without the repository.
CACHE_XML_DIR = Path(os.environ.get("MORPHTRANSFER_XML_CACHE", Path.home() / ".cache" / "morphtransfer" / "xml"))


def render(name: str) -> str:
    """The MJCF text of one generated target model."""
    if name not in GENERATORS:
        raise KeyError(f"no generator for {name!r}; known: {sorted(GENERATORS)}")
    spec = GENERATORS[name]()
    spec.compile()  # validates the edit before anything is written
    return to_xml(spec)


def to_xml(spec: mujoco.MjSpec) -> str:
    """``spec.to_xml()``, keeping the compiler's ``settotalmass``.

    MuJoCo 3.3's XML writer drops ``settotalmass`` (the stock HalfCheetah sets 14 kg),
    which would silently double the three-legged cheetah's mass; put it back.
    """
    text = spec.to_xml()
    total = spec.compiler.settotalmass
    if total > 0 and "settotalmass" not in text:
        text, count = re.subn(r"<compiler ", f'<compiler settotalmass="{total:g}" ', text, count=1)
        if count != 1:
            raise RuntimeError("could not find the <compiler> element to restore settotalmass")
    return text


def write_all(directory: Path = REPO_XML_DIR) -> list[Path]:
    """Generate every target model into ``directory``; returns the written paths."""
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name in sorted(GENERATORS):
        path = directory / name
        # Write atomically so a crash never leaves a half-written model behind.
        with tempfile.NamedTemporaryFile("w", dir=directory, delete=False, suffix=".tmp") as tmp:
            tmp.write(render(name))
        os.replace(tmp.name, path)
        written.append(path)
    return written


def stale_files(directory: Path = REPO_XML_DIR) -> list[str]:
    """Names of generated files in ``directory`` that differ from the generators."""
    stale = []
    for name in sorted(GENERATORS):
        path = directory / name
        if not path.exists() or path.read_text() != render(name):
            stale.append(name)
    return stale


def xml_path(name: str) -> Path:
    """Path of a generated model: the committed file if it exists, else a cached one."""
    committed = REPO_XML_DIR / name
    if committed.exists():
        return committed
    cached = CACHE_XML_DIR / name
    if not cached.exists() or cached.read_text() != render(name):
        write_all(CACHE_XML_DIR)
    return cached


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="only check; exit 1 if a file differs")
    parser.add_argument("--dir", type=Path, default=REPO_XML_DIR, help="output folder (default: xml/)")
    args = parser.parse_args(argv)
    if args.check:
        stale = stale_files(args.dir)
        for name in stale:
            print(f"stale: {args.dir / name} (run python -m morphtransfer_envs.generate)")
        return 1 if stale else 0
    for path in write_all(args.dir):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
