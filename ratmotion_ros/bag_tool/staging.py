"""
Where a bag is written until it is whole: a hidden staging directory beside the output.

The output is written into ``.ratmotion_bag.PID.RANDOM.partial`` beside the output path, named
after the writing process, and renamed into place only once the writer has closed it, so an
interrupted or failed run leaves nothing that looks like a complete bag. One that a killed
process left behind is removed by :func:`remove_stale_staging`.
"""

from dataclasses import dataclass
import errno
import os
from pathlib import Path
import re
import shutil
import sqlite3
import tempfile

from .errors import BagToolError

# A staging directory: the tool's name, the writer's pid, mkdtemp's 8 random characters.
_STAGING_PREFIX = '.ratmotion_bag.'
_STAGING_SUFFIX = '.partial'
_STAGING = re.compile(r'\.ratmotion_bag\.(?P<pid>[0-9]+)\.[a-z0-9_]{8}\.partial')
# The longest name the writer gives a file of the bag, after the bag's name, per storage.
_LONGEST_SUFFIX = {'sqlite3': '.db3-journal', 'mcap': '.mcap'}
# SQLite's unix VFS opens no longer path (MAX_PATHNAME in sqlite3.c).
SQLITE_MAX_PATH = 512


@dataclass(frozen=True)
class RemovedStaging:
    """
    A staging directory of a process that no longer runs, removed by a later run.

    Attributes
    ----------
    path : str
        The directory.
    pid : int
        The process that created it.

    """

    path: str
    pid: int


def _pid_running(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        # Another user's process.
        return True
    except OverflowError:
        return False
    return True


def _stale_staging_pid(entry):
    """Return the pid of a dead process whose staging directory ``entry`` is, else None."""
    match = _STAGING.fullmatch(entry.name)
    if match is None or entry.is_symlink() or not entry.is_dir():
        return None
    pid = int(match['pid'])
    if _pid_running(pid):
        return None
    try:
        content = list(entry.iterdir())
    except OSError:
        return None
    if len(content) > 1 or content and (content[0].is_symlink() or not content[0].is_dir()):
        return None
    return pid


def remove_stale_staging(output_bag):
    """
    Remove the staging directories that killed runs left beside ``output_bag``.

    A staging directory is stale when the process named by the pid in its name no longer runs
    (a run killed by SIGKILL, or a crashed machine). Only directories that hold nothing but the
    bag being written are removed.

    Parameters
    ----------
    output_bag : str or os.PathLike
        An output bag path; its parent directory is searched.

    Returns
    -------
    tuple of RemovedStaging
        The directories removed.

    """
    parent = Path(output_bag).parent
    try:
        entries = sorted(parent.iterdir())
    except OSError:
        return ()
    removed = []
    for entry in entries:
        try:
            pid = _stale_staging_pid(entry)
        except OSError:
            # Not ours to judge: an entry this process may not even look into.
            continue
        if pid is not None:
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(RemovedStaging(str(entry), pid))
    return tuple(removed)


def _longest_name(output_bag, storage):
    """Bytes the output bag's name may have, and the limits that set it."""
    suffix = len(_LONGEST_SUFFIX[storage])
    name_max = os.pathconf(output_bag.parent, 'PC_NAME_MAX')
    longest, limits = name_max - suffix, f'file names of at most {name_max} bytes'
    if storage == 'sqlite3':
        # While written: PARENT/.ratmotion_bag.PID.RANDOM.partial/NAME/NAME.db3-journal.
        staging = len(os.fsencode(os.path.abspath(output_bag.parent))) + 1 + \
            len(f'{_STAGING_PREFIX}{os.getpid()}.') + 8 + len(_STAGING_SUFFIX)
        by_path = (SQLITE_MAX_PATH - staging - 2 - suffix) // 2
        if by_path < longest:
            longest = by_path
            limits = (f'SQLite opens paths of at most {SQLITE_MAX_PATH} bytes, and the storage '
                      'file is written two directories below the output directory; a shorter '
                      'directory or --storage mcap allows more')
    return longest, limits


def _check_name_length(output_bag, storage):
    name_bytes = len(os.fsencode(output_bag.name))
    longest, limits = _longest_name(output_bag, storage)
    if name_bytes > longest:
        raise BagToolError(
            f'output bag name {output_bag.name[:40]}... is {name_bytes} bytes long; in '
            f'{output_bag.parent} with {storage} storage it may have at most {longest} bytes '
            f'({limits})')


def staging_dir(output_bag, storage):
    """Create the hidden staging directory beside ``output_bag`` that the bag is written into."""
    parent = output_bag.parent
    try:
        if parent.exists() and not parent.is_dir():
            raise BagToolError(f'{parent} is not a directory; the output bag needs an existing '
                               'directory to be written into')
        if not parent.is_dir():
            raise BagToolError(f'directory {parent} of the output bag does not exist')
        _check_name_length(output_bag, storage)
        if output_bag.exists() or output_bag.is_symlink():
            raise BagToolError(f'output bag {output_bag} exists already; not overwriting it')
        return Path(tempfile.mkdtemp(prefix=f'{_STAGING_PREFIX}{os.getpid()}.',
                                     suffix=_STAGING_SUFFIX, dir=parent))
    except OSError as error:
        raise BagToolError(f'cannot write into {parent}: {os_reason(error)}') from None


def os_reason(error):
    """Say why writing failed: a full disk by name, else the system's own text."""
    if isinstance(error, OSError) and error.errno == errno.ENOSPC or \
            isinstance(error, sqlite3.Error) and 'full' in str(error):
        return f'the disk is full ({error})'
    return str(error)
