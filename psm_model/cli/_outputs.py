"""The commands' output and stream policy: outputs checked before any work, stdout refused when
closed, a ``--params`` pipe read once (data to stdout: :func:`psm_model._files.write_stdout`,
flushed, a failed write an error, not lost).

The mechanics are in :mod:`psm_model._files`; the policy is documented in docs/cli.md.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys

from psm_model._files import display_path, output_target
from psm_model.errors import InputFileError


def check_stdout(what: str) -> None:
    """Refuse, before any work, to write ``what`` to a closed stdout (``cmd >&-``).

    A console script started with stdout closed is refused by its launcher already
    (:func:`psm_model.cli._launch.launch`); this catches a ``sys.stdout`` that is missing or
    closed otherwise (``python -m``, a caller in the same process).

    Raises:
        InputFileError: naming what would have gone there and how to write it to a file.
    """
    stream = sys.stdout
    try:
        usable = stream is not None and not stream.closed and os.fstat(stream.fileno()) is not None
    except io.UnsupportedOperation:  # a stdout without a descriptor (captured in tests): usable
        usable = True
    except (OSError, ValueError, AttributeError):
        usable = False
    if not usable:
        raise InputFileError("<stdout>", None, f"stdout is closed: nowhere to write {what}; give -o FILE")


#: The files a "not written by this run" warning names; the rest are counted.
NOT_WRITTEN_SHOWN = 5


def warn_not_written(program: str, names: list[str], before: str, after: str = "") -> None:
    """One stderr warning about files beside a run's outputs that it did not write (an earlier
    run's, left as they are): ``<program>: warning: <before><the first names> and N more<after>``;
    nothing when ``names`` is empty."""
    if not names:
        return
    shown = ", ".join(names[:NOT_WRITTEN_SHOWN])
    if len(names) > NOT_WRITTEN_SHOWN:
        shown += f" and {len(names) - NOT_WRITTEN_SHOWN} more"
    print(f"{program}: warning: {before}{shown}{after}", file=sys.stderr)


def check_outputs(outputs, inputs=()) -> None:
    """Refuse outputs that cannot be written, before any work is done.

    Each output must be a file name (not ``-``: no file output here goes to stdout) that the
    output policy accepts (:func:`psm_model._files.output_target`: a new or writable regular
    file in an existing, writable folder, or a symbolic link to one, or a character device or
    FIFO; a name the file system can hold), and must differ from the other outputs and from
    the inputs (compared as resolved paths).

    Args:
        outputs: ``(option, path)`` pairs, e.g. ``("-o", Path("a.csv"))``; a None path is skipped.
        inputs: ``(what, path)`` pairs of the files read; a None path (or ``-``) is skipped.

    Raises:
        OSError: naming the output path and the reason (see :func:`psm_model._files.output_target`).
        InputFileError: ``-`` given, or an output that is an input or another output.
    """
    seen: dict[str, str] = {}
    for what, path in inputs:
        if path is not None and os.fspath(path) != "-":
            seen.setdefault(os.path.realpath(path), what)
    for option, path in outputs:
        if path is None:
            continue
        if os.fspath(path) == "-":
            hint = "leave -o out to write to stdout" if option == "-o" else "this output cannot go to stdout"
            raise InputFileError("-", None, f"{option} needs a file name; {hint}")
        kind, target = output_target(path, option)
        if kind == "stream":  # a device or FIFO may take several outputs
            continue
        resolved = os.path.realpath(target)
        if resolved in seen:
            raise InputFileError(display_path(path), None, f"{option} names the same file as {seen[resolved]}")
        seen[resolved] = option


@contextlib.contextmanager
def readable_params(value):
    """The ``--params`` value as something the model loaders may read more than once.

    A shipped name or a regular file is returned as is. A pipe or FIFO (``--params <(cmd)``)
    can be read only once: it is read here (bounded, validated, errors naming it as given) and
    a private temporary copy of its bytes is yielded, removed afterwards.
    """
    text = os.fspath(value) if isinstance(value, (str, os.PathLike)) else value
    if text == "-":  # standard input, read once like any pipe
        text = "/dev/stdin"
    if not isinstance(text, str) or os.path.isfile(text) or not os.path.lexists(text):
        yield text if text == "/dev/stdin" else value
        return
    import tempfile

    from psm_model.description.cache import PARAMS_PREFIX
    from psm_model.description.parameter_files import check_parameter_file
    from psm_model.description.params import read_parameter_file

    _, payload, label = read_parameter_file(text)
    gravity_file = check_parameter_file(payload, text, label)  # a gravity file is reduced once the variant is known
    # the copy is named after its source, so later messages that name it say where it came from
    source = "stdin" if text == "/dev/stdin" else "".join(c if c.isalnum() or c in "-_" else "-" for c in text)
    with tempfile.TemporaryDirectory(prefix=PARAMS_PREFIX) as folder:
        copy = os.path.join(folder, source.strip("-")[-60:] + (".json" if gravity_file else ".yaml"))
        with open(copy, "wb") as handle:
            handle.write(payload)
        yield copy
