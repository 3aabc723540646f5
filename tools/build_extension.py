"""Build the installable Blender extension: one zip per platform, ``build/greenflux-<version>-<platform>.zip``.

    python tools/build_extension.py              # resolve and download the wheels, then zip (make extension)
    python tools/build_extension.py --no-wheels  # zip without wheels (tests; no network)

The wheels are the full dependency closure of requirements-extension.txt, chosen by pip's resolver
for every platform and Python of compatibility.py (``pip install --dry-run --report`` with
``--only-binary=:all: --platform ... --python-version ...``), constrained by the pins of
requirements.txt and by the numpy each Blender ships; numpy itself is Blender's and is not bundled.
Each platform's wheels (for Python 3.11 and 3.13 together) are downloaded into
build/wheels/<platform>/ (never into git), listed in that zip's manifest, and the resolver's
choice is written beside the zip (``<zip name>.resolved.json``), the way Blender's extension system installs them
(https://docs.blender.org/manual/en/latest/advanced/extensions/python_wheels.html); the zips are
split by platform as Blender's own ``extension build --split-platforms`` splits them.
"""

from __future__ import annotations

import argparse
import fnmatch
import importlib.util
import json
import re
import subprocess
import sys
import tempfile
import tomllib
import urllib.parse
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = "blender_manifest.toml"
# Development files that are not part of the add-on, on top of the manifest's paths_exclude_pattern.
EXCLUDE = ("/tests/", "/benchmarks/", "/tools/", "/.ci/", "/.venv/", "/build/", "/dist/", "/out/", "/.gl/",
           "/.whl/", "__pycache__/", ".pytest_cache/", ".hypothesis/", "*.egg-info/", "*.pyc", "/.*",
           "/Makefile", "/pyproject.toml", "/requirements*.txt",
           "/gpu/distributed.py", "/examples/")  # Dask: batch machines, not Blender


def _load_compatibility(root=ROOT):
    """compatibility.py of the tree being built (stdlib only), without importing the package."""
    spec = importlib.util.spec_from_file_location("greenflux_compatibility", Path(root) / "compatibility.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


compatibility = _load_compatibility()


def _canonical(name: str) -> str:
    """PEP 503 name: case, '-', '_' and '.' do not matter."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pinned_requirements(path=ROOT / "requirements.txt") -> dict[str, str]:
    """``{canonical name: 'name==version'}`` of every ``name==version`` line of a requirements file."""
    pins = {}
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        line = line.split("#", 1)[0].strip()
        m = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)\s*==\s*([^\s;]+)", line)
        if m:
            pins[_canonical(m.group(1))] = f"{m.group(1)}=={m.group(2)}"
    return pins


def constraints(python: str, root=ROOT) -> list[str]:
    """The resolver's constraints for ``python``: every pin of requirements.txt but numpy's (the
    development venv's versions are the tested ones), and the numpy Blender ships with that Python."""
    pins = pinned_requirements(Path(root) / "requirements.txt")
    pins.pop("numpy", None)
    pins.pop("bpy", None)
    return sorted(pins.values()) + [compatibility.BLENDER_NUMPY[python]]


def _platform_options(python: str, platform: str) -> list[str]:
    options = ["--only-binary=:all:", "--python-version", python, "--implementation", "cp"]
    for tag in compatibility.PLATFORMS[platform]:
        options += ["--platform", tag]
    return options


def resolve_command(python: str, platform: str, requirements, constraints_file, report) -> list[str]:
    """pip's resolver, run without installing anything, for ``platform`` and ``python``."""
    return [sys.executable, "-m", "pip", "install", "--dry-run", "--ignore-installed", "--quiet",
            "--disable-pip-version-check", "--report", str(report), *_platform_options(python, platform),
            "-r", str(requirements), "-c", str(constraints_file)]


def resolve(python: str, platform: str, root=ROOT) -> list[dict]:
    """What pip's resolver installs for requirements-extension.txt on ``platform`` with ``python``:
    ``[{name, version, wheel}]`` sorted by name, numpy (Blender's own) left out."""
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        (work / "constraints.txt").write_text("\n".join(constraints(python, root)) + "\n", encoding="utf-8")
        command = resolve_command(python, platform, Path(root) / "requirements-extension.txt",
                                  work / "constraints.txt", work / "report.json")
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode:
            raise SystemExit(f"pip could not resolve the extension's wheels for Python {python} on {platform}:\n"
                             + done.stdout + done.stderr)
        report = json.loads((work / "report.json").read_text(encoding="utf-8"))
    chosen = []
    for item in report["install"]:
        name, version = item["metadata"]["name"], item["metadata"]["version"]
        wheel = urllib.parse.unquote(item["download_info"]["url"].rsplit("/", 1)[-1].split("#")[0])
        if not wheel.endswith(".whl"):
            raise SystemExit(f"{name} {version}: the resolver chose {wheel}, not a wheel")
        if _canonical(name) != "numpy":
            chosen.append({"name": name, "version": version, "wheel": wheel})
    return sorted(chosen, key=lambda w: _canonical(w["name"]))


def check_pure_wheels_agree(resolved: dict[str, list[dict]], platform: str) -> None:
    """Blender installs one version of a package from a zip: a pure-Python wheel shared by the
    Pythons must be the same version for all of them."""
    versions: dict[str, set[str]] = {}
    for wheels in resolved.values():
        for w in wheels:
            if w["wheel"].endswith("-none-any.whl"):
                versions.setdefault(_canonical(w["name"]), set()).add(w["version"])
    split = {name: sorted(v) for name, v in versions.items() if len(v) > 1}
    if split:
        raise SystemExit(f"{platform}: the Pythons' resolutions chose different versions of pure wheels "
                         f"{split}: pin them in requirements.txt")


def download_wheels(resolved: list[dict], python: str, platform: str, dest) -> list[Path]:
    """The resolved wheels in ``dest`` (pip downloads those not there yet), exactly the files named."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    wanted = [w for w in resolved if not (dest / w["wheel"]).is_file()]
    if wanted:
        command = [sys.executable, "-m", "pip", "download", "--no-deps", "--quiet", "--disable-pip-version-check",
                   *_platform_options(python, platform), "--dest", str(dest),
                   *(f"{w['name']}=={w['version']}" for w in wanted)]
        subprocess.run(command, check=True)
    missing = [w["wheel"] for w in resolved if not (dest / w["wheel"]).is_file()]
    if missing:
        raise SystemExit(f"{dest}: pip did not download {', '.join(missing)}")
    return [dest / w["wheel"] for w in resolved]


def platform_wheels(platform: str, cache=None, root=ROOT) -> tuple[list[Path], dict]:
    """Resolve and download ``platform``'s wheels for every supported Python into ``cache``
    (default build/wheels/<platform>, kept between builds): (one file per wheel, sorted; the
    resolver's choice ``{platform, pythons: {python: [{name, version, wheel}]}}``)."""
    dest = Path(cache) if cache is not None else Path(root) / "build" / "wheels" / platform
    resolved = {python: resolve(python, platform, root) for python in compatibility.BLENDER_PYTHONS}
    check_pure_wheels_agree(resolved, platform)
    files = {}
    for python, wheels in resolved.items():
        for path in download_wheels(wheels, python, platform, dest):
            files[path.name] = path
    return [files[name] for name in sorted(files)], {"platform": platform, "pythons": resolved}


def manifest_with_wheels(text: str, wheels) -> str:
    """The manifest text with its top-level ``wheels = [...]`` replaced by ``./wheels/<file>`` entries."""
    entries = "".join(f'\n    "./wheels/{Path(w).name}",' for w in wheels)
    value = f"wheels = [{entries}\n]" if entries else "wheels = []"
    new, count = re.subn(r"(?ms)^wheels\s*=\s*\[.*?\]", lambda _: value, text, count=1)
    if not count:
        head, sep, tail = text.partition("\n[")  # keep it before the first table
        new = f"{head.rstrip()}\n{value}\n{sep}{tail}" if sep else f"{text.rstrip()}\n{value}\n"
    tomllib.loads(new)  # must stay valid TOML
    return new


def manifest_for_platform(text: str, platform: str, wheels) -> str:
    """The manifest of one platform's zip: ``platforms = [platform]`` and that platform's wheels."""
    new, count = re.subn(r"(?m)^platforms\s*=\s*\[.*?\]", f'platforms = ["{platform}"]', text, count=1)
    if not count:
        raise SystemExit(f"{MANIFEST}: no top-level 'platforms = [...]' line")
    new = manifest_with_wheels(new, wheels)
    if tomllib.loads(new)["platforms"] != [platform]:
        raise SystemExit(f"{MANIFEST}: could not set platforms to {platform}")
    return new


def _excluded(relative: str, is_dir: bool, patterns) -> bool:
    """gitignore-like matching of the manifest's ``paths_exclude_pattern``: a leading '/' anchors
    at the root, a trailing '/' matches folders only, otherwise a name anywhere."""
    name = relative.rsplit("/", 1)[-1]
    for pattern in patterns:
        if pattern.endswith("/") and not is_dir:
            continue
        pat = pattern.strip("/")
        if pattern.startswith("/"):
            if fnmatch.fnmatchcase(relative, pat):
                return True
        elif fnmatch.fnmatchcase(name, pat):
            return True
    return False


def extension_files(root=ROOT, manifest: dict | None = None) -> list[Path]:
    """The files of the extension under ``root``, relative, sorted."""
    root = Path(root)
    manifest = manifest or tomllib.loads((root / MANIFEST).read_text(encoding="utf-8"))
    patterns = tuple(manifest.get("build", {}).get("paths_exclude_pattern", ())) + EXCLUDE
    files = []

    def walk(folder: Path):
        for entry in sorted(folder.iterdir()):
            relative = entry.relative_to(root).as_posix()
            if entry.is_symlink() or _excluded(relative, entry.is_dir(), patterns):
                continue
            if entry.is_dir():
                walk(entry)
            else:
                files.append(Path(relative))
    walk(root)
    return files


def zip_name(manifest: dict, platform: str) -> str:
    """Blender's name for a split-platform package: ``<id>-<version>-<platform with _>.zip``."""
    return f"{manifest['id']}-{manifest['version']}-{platform.replace('-', '_')}.zip"


def build(root=ROOT, out_dir=None, wheels=None, download=True, platforms=None) -> list[Path]:
    """Zip the extension into ``out_dir`` (default root/build), one zip per platform, each with its
    ``blender_manifest.toml`` at the zip's root. ``wheels``: ``{platform: [wheel files]}`` to
    bundle; None resolves and downloads them when ``download`` is true, or bundles none."""
    root = Path(root)
    out_dir = Path(out_dir) if out_dir is not None else root / "build"
    out_dir.mkdir(parents=True, exist_ok=True)
    text = (root / MANIFEST).read_text(encoding="utf-8")
    manifest = tomllib.loads(text)
    platforms = list(platforms or manifest["platforms"])
    unknown = [p for p in platforms if p not in compatibility.PLATFORMS]
    if unknown:
        raise SystemExit(f"{MANIFEST}: platforms {unknown} have no wheel tags in compatibility.PLATFORMS")
    files = [r for r in extension_files(root, manifest) if r.as_posix() != MANIFEST]
    targets = []
    for platform in platforms:
        target = out_dir / zip_name(manifest, platform)
        if wheels is not None:
            bundled = [Path(w) for w in wheels.get(platform, ())]
        elif download:
            bundled, resolved = platform_wheels(platform, root=root)
            # what the resolver chose, beside the zip (tests compare the zip with it)
            target.with_suffix(".resolved.json").write_text(json.dumps(resolved, indent=1) + "\n", encoding="utf-8")
        else:
            bundled = []
        packed_manifest = manifest_for_platform(text, platform, bundled)
        partial = target.with_name(f".{target.name}")  # never leave a half-written zip under the real name
        try:
            with zipfile.ZipFile(partial, "w", compression=zipfile.ZIP_DEFLATED) as z:
                z.writestr(MANIFEST, packed_manifest)
                for relative in files:
                    z.write(root / relative, relative.as_posix())
                for wheel in bundled:
                    # Wheels are zips already: stored, not deflated again.
                    z.write(wheel, f"wheels/{wheel.name}", compress_type=zipfile.ZIP_STORED)
        except BaseException:
            partial.unlink(missing_ok=True)
            raise
        partial.replace(target)
        targets.append(target)
    return targets


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--no-wheels", action="store_true", help="bundle no wheels (no download)")
    parser.add_argument("--out", default=str(ROOT / "build"), help="output folder (default: build/)")
    parser.add_argument("--platform", action="append", choices=sorted(compatibility.PLATFORMS),
                        help="build only this platform's zip (repeatable; default: the manifest's platforms)")
    args = parser.parse_args(argv)
    for target in build(ROOT, args.out, download=not args.no_wheels, platforms=args.platform):
        with zipfile.ZipFile(target) as z:
            wheels = [n for n in z.namelist() if n.startswith("wheels/")]
        print(f"{target}: {len(wheels)} wheels, {target.stat().st_size / 2**20:.1f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
