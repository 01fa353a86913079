"""OpenFOAM case plumbing: FoamFile headers and the system/ files blockMesh and checkMesh need."""

from __future__ import annotations

import os
from pathlib import Path

from .._atomic import atomic_write_text
from ..errors import ExportError

__all__ = ["foam_header", "prepare_case", "write_system_files"]


def foam_header(cls: str, obj: str, location: str | None = None, note: str | None = None) -> str:
    """The ``FoamFile`` dictionary that opens every OpenFOAM file.

    Examples
    --------
    >>> print(foam_header("dictionary", "controlDict", "system").splitlines()[3])
        format      ascii;
    """
    lines = ["FoamFile", "{", "    version     2.0;", "    format      ascii;",
             f"    class       {cls};"]
    if note:
        lines.append(f'    note        "{note}";')
    if location:
        lines.append(f'    location    "{location}";')
    lines += [f"    object      {obj};", "}", "// written by mbtopo", ""]
    return "\n".join(lines) + "\n"


_CONTROL = """application     simpleFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         1;
deltaT          1;
writeControl    timeStep;
writeInterval   1;
purgeWrite      0;
writeFormat     ascii;
writePrecision  17;
writeCompression off;
timeFormat      general;
timePrecision   6;
runTimeModifiable false;
"""

_SCHEMES = """ddtSchemes      { default steadyState; }
gradSchemes     { default Gauss linear; }
divSchemes      { default none; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes   { default corrected; }
"""

_SOLUTION = """solvers {}
SIMPLE { nNonOrthogonalCorrectors 0; }
"""


def prepare_case(case_dir: str | os.PathLike[str]) -> Path:
    """Create ``case_dir`` and ``case_dir/system`` if missing; return the case path.

    Raises
    ------
    ExportError
        The parent of ``case_dir`` does not exist, or a folder cannot be created.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     (prepare_case(Path(d) / "case") / "system").is_dir()
    True
    """
    case = Path(case_dir)
    if case.exists() and not case.is_dir():
        raise ExportError(f"{case}: exists and is not a folder (an OpenFOAM case is a folder)")
    if not case.parent.is_dir():
        raise ExportError(f"{case}: folder {case.parent} does not exist")
    try:
        (case / "system").mkdir(parents=False, exist_ok=True) if case.is_dir() else \
            (case / "system").mkdir(parents=True)
    except OSError as exc:
        raise ExportError(f"{case}: cannot create the case folder: {exc.strerror}") from exc
    return case


def write_system_files(case: Path, overwrite: bool) -> list[Path]:
    """Write minimal ``controlDict``, ``fvSchemes`` and ``fvSolution`` into ``case/system``.

    Files that exist are kept (they are the user's case settings) unless ``overwrite``.
    Each file is written atomically.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     [p.name for p in write_system_files(prepare_case(Path(d) / "c"), False)]
    ['controlDict', 'fvSchemes', 'fvSolution']
    """
    out = []
    for name, body in (("controlDict", _CONTROL), ("fvSchemes", _SCHEMES), ("fvSolution", _SOLUTION)):
        path = case / "system" / name
        if path.exists() and not overwrite:
            continue
        atomic_write_text(path, foam_header("dictionary", name, "system") + body)
        out.append(path)
    return out
