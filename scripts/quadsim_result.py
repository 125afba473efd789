"""Opening quadsim result files from Python, refusing what cannot be trusted
(docs/results.md, "Checksums"). The plotting and report scripts read results through this module:

    from quadsim_result import ResultError, open_result, reading, text

    with open_result(path) as file, reading(path):
        name = text(file.attrs["scenario_name"])
        state = file["trajectory/state"][:]

Results are checksummed (docs/results.md): HDF5 verifies the metadata and every
chunk as it reads them, and h5py turns a failed check into an OSError. Here that
becomes a CorruptResult, "FILE: corrupt or not a quadsim result: WHY", exit
status 4 like `quadsim metrics`; a file that is no quadsim result at all (missing,
not HDF5, another program's HDF5, a newer layout) is a ResultError of exit
status 2, the scripts' code for wrong input.
"""

import contextlib
from pathlib import Path

import h5py

FORMAT = "quadsim-result"
FORMAT_VERSION = 1  # SPEC §9
EXIT_NOT_A_RESULT = 2
EXIT_CORRUPT = 4
# HDF5 looks for its signature at 0, 512, 1024, 2048, ... (after a user block).
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


class ResultError(Exception):
    """The file is not a quadsim result this script can use."""
    exit_code = EXIT_NOT_A_RESULT


class CorruptResult(ResultError):
    """The file looks like HDF5 but HDF5 cannot read it: truncated, or a
    checksum does not match."""
    exit_code = EXIT_CORRUPT

    def __init__(self, path, why):
        super().__init__(f"{path}: corrupt or not a quadsim result: {why}")


def text(value) -> str:
    """A string attribute as str: fixed-length strings (this layout) read as
    bytes, variable-length ones (the unchecked layout) as str."""
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def has_hdf5_signature(path: Path) -> bool:
    with path.open("rb") as file:
        size = path.stat().st_size
        offset = 0
        while offset + len(HDF5_SIGNATURE) <= size:
            file.seek(offset)
            if file.read(len(HDF5_SIGNATURE)) == HDF5_SIGNATURE:
                return True
            offset = 512 if offset == 0 else 2 * offset
    return False


@contextlib.contextmanager
def reading(path):
    """Turns HDF5's read errors (a chunk or header that fails its checksum, a
    truncated file) inside the block into CorruptResult."""
    try:
        yield
    except OSError as error:
        raise CorruptResult(path, error) from None


def open_result(path) -> h5py.File:
    """Opens a quadsim result read-only after checking that it is one: HDF5 that
    opens, format "quadsim-result", format_version 1."""
    path = Path(path)
    try:
        if not has_hdf5_signature(path):
            raise ResultError(f"{path}: not a quadsim result (not an HDF5 file)")
    except OSError as error:
        raise ResultError(f"{path}: not a quadsim result: cannot read it ({error})") from None
    with reading(path):
        file = h5py.File(path, "r")
    try:
        with reading(path):
            if text(file.attrs.get("format", "")) != FORMAT:
                raise ResultError(f"{path}: not a quadsim result "
                                  f"(no format = \"{FORMAT}\" attribute)")
            version = int(file.attrs.get("format_version", 0))
            if version != FORMAT_VERSION:
                raise ResultError(f"{path}: result layout version {version}; "
                                  f"this script reads version {FORMAT_VERSION}")
    except BaseException:
        file.close()
        raise
    return file
