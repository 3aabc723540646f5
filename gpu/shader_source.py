"""Assemble GLSL compute shaders from the files in ``shaders/``.

A tiny preprocessor: ``#version`` first, then the ``#define`` block for the scene's features, then
the GPU contract's names (gpu/contract.py: binding points, record strides, lamp kinds and their
feature flags, ledger categories), then the entry file with its ``#include "piece.glsl"`` lines
replaced by the pieces (each once). A ``#line`` directive before every piece and after every
include keeps compiler messages pointing at the real file and line; :meth:`ShaderSource.explain`
turns Mesa/NVIDIA "S:L" or "S(L)" locations back into ``file:line``.
"""

from __future__ import annotations

import re
from pathlib import Path

from .contract import define_lines as contract_lines

SHADER_DIR = Path(__file__).resolve().parent.parent / "shaders"
_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')
_VERSION = re.compile(r"^\s*#\s*version\b")
LINE_BASE = 100_000


class ShaderSource:
    """The assembled text and the table of source-string numbers to file names."""

    def __init__(self, text: str, files: list[str]):
        self.text = text
        self.files = files

    def explain(self, message: str) -> str:
        """Replace the compiler's locations (Mesa ``S:L(C)``, NVIDIA ``S(L)``) with ``file:line``."""
        def where(string: str, line: str) -> str:
            i, n = int(string), int(line)
            if n >= LINE_BASE:
                i, n = divmod(n, LINE_BASE)
            return f"{self.files[i] if 0 <= i < len(self.files) else f'<string {i}>'}:{n}"
        message = re.sub(r"(?m)^(\d+):(\d+)\((\d+)\)", lambda m: f"{where(m[1], m[2])}:{m[3]}", message)
        return re.sub(r"(?m)^(\d+)\((\d+)\)", lambda m: where(m[1], m[2]), message)


def _define_lines(defines: dict) -> list[str]:
    lines = []
    for key in sorted(defines):
        if not re.fullmatch(r"[A-Z_][A-Z0-9_]*", key):
            raise ValueError(f"bad shader define name {key!r}")
        value = defines[key]
        value = int(value) if isinstance(value, bool) else value
        lines.append(f"#define {key} {value}")
    return lines


def assemble(entry: str, defines: dict | None = None, shader_dir: Path = SHADER_DIR) -> ShaderSource:
    """Build the compute shader ``entry`` (a file in ``shader_dir``) with ``defines`` and the GPU
    contract injected."""
    files: list[str] = []
    out: list[str] = []
    seen: set[str] = set()

    def emit(name: str):
        path = shader_dir / name
        if not path.is_file():
            raise FileNotFoundError(f"shader piece {name!r} not found in {shader_dir}")
        index = len(files)
        files.append(name)
        out.append(f"#line {index * LINE_BASE + 1} {index}")
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            if _VERSION.match(line):
                out.append("")  # keep numbering; #version is emitted once at the top
                continue
            m = _INCLUDE.match(line)
            if m:
                if m.group(1) not in seen:
                    seen.add(m.group(1))
                    emit(m.group(1))
                out.append(f"#line {index * LINE_BASE + number + 1} {index}")
                continue
            out.append(line)

    seen.add(entry)
    emit(entry)
    header = ["#version 430", *_define_lines(defines or {}), *contract_lines(defines)]
    return ShaderSource("\n".join(header + out) + "\n", files)
