"""The entry of a campaign's tasks on the cluster: shipped, with the cosim modules a rollout
needs and the FMUs, in the campaign's bundle (cosim/campaign_cluster.py), a zip that Dask
places on the scheduler's and every worker's sys.path. Inside the bundle this module is
named campaign_worker_<hash of the bundle's contents>, so two versions of the code on one
cluster never take each other's entry.

It imports only the standard library at the top: the scheduler unpickles the task graph,
which names this module's run_task, and needs nothing else of the project. The rollout's
modules (campaign_run and what it imports) are imported from the bundle on first use in
each worker process; an FMU is extracted from the bundle once per worker process, into a
directory named by its SHA-256, and reused by every later task. A campaign on the compiled
rollout (rollout = "compiled") ships its binary as well: it, the valve FMU and the compiled
brake FMU are written as files named by their SHA-256 once per worker process, and one
brake-rollout process per worker process runs every task's rollout (cosim/compiled_rollout.py).

Bundle layout: campaign_worker_<hash>.py, cosim/<module>.py, fmus/<sha256> (the FMU files),
bin/<sha256> (the compiled rollout, brake-rollout, for the Linux x86-64 workers it was built
for).
"""
import hashlib
import importlib
import io
import os
import shutil
import sys
import tempfile
import threading
import types
import zipfile

BUNDLE = os.path.dirname(os.path.abspath(__file__))  # the zip this module was imported from
CODE = os.path.join(BUNDLE, "cosim")  # zipimport takes a directory inside the zip as a path entry
# the modules of cosim/ a rollout imports (campaign_run and its imports, transitively)
SHIPPED = ("campaign_run", "campaign_spec", "master", "brake_port", "antiskid_law", "Wheel", "compiled_rollout")
BINARIES = ("rollout",)  # the roles shipped under bin/, executables

_lock = threading.Lock()
_extracted: dict[str, str] = {}  # sha256 of an FMU -> the directory it is extracted to
_written: dict[str, str] = {}  # sha256 of a shipped file -> where it is written


def _code() -> types.ModuleType:
    """campaign_run from this bundle: the bundle's cosim/ first on sys.path, and any of the
    SHIPPED modules that an earlier bundle (another version of the code) left in sys.modules
    dropped, so that every one comes from this bundle."""
    with _lock:
        if CODE not in sys.path:
            sys.path.insert(0, CODE)
        stale = [m for m in SHIPPED if m in sys.modules
                 and not str(getattr(sys.modules[m], "__file__", "")).startswith(CODE + os.sep)]
        for m in stale:
            del sys.modules[m]
        if stale:
            importlib.invalidate_caches()
        return importlib.import_module("campaign_run")


def check() -> str | None:
    """None if this process can run the rollouts, else what it lacks, in one line (the
    ImportError of a package the rollout needs: fmpy, numpy, pythonfmu, ...)."""
    try:
        _code()
    except ImportError as e:
        return f"{type(e).__name__}: {e}"
    return None


def fmu_dir(sha: str) -> str:
    """The FMU of SHA-256 `sha`, extracted from the bundle into a directory beside it (the
    worker's local directory, its own for each worker process), once per process."""
    with _lock:
        if sha in _extracted:
            return _extracted[sha]
        with zipfile.ZipFile(BUNDLE) as bundle:
            data = bundle.read(f"fmus/{sha}")
        if hashlib.sha256(data).hexdigest() != sha:
            raise RuntimeError(f"the bundle's FMU fmus/{sha} does not have its hash")
        root = os.path.join(os.path.dirname(BUNDLE), "campaign-fmus")
        os.makedirs(root, exist_ok=True)
        target = os.path.join(root, sha)
        if not os.path.isdir(target):  # another worker process on the same directory may have it
            tmp = tempfile.mkdtemp(dir=root)
            zipfile.ZipFile(io.BytesIO(data)).extractall(tmp)
            try:
                os.rename(tmp, target)
            except OSError:  # extracted meanwhile by that other process
                shutil.rmtree(tmp, ignore_errors=True)
        _extracted[sha] = target
        return target


def shipped_file(sha: str, folder: str) -> str:
    """The bundle's `folder`/<sha> (an FMU of fmus/, an executable of bin/) written as a file
    named by its SHA-256 beside the bundle, once per process."""
    with _lock:
        if sha in _written:
            return _written[sha]
        with zipfile.ZipFile(BUNDLE) as bundle:
            data = bundle.read(f"{folder}/{sha}")
        if hashlib.sha256(data).hexdigest() != sha:
            raise RuntimeError(f"the bundle's {folder}/{sha} does not have its hash")
        root = os.path.join(os.path.dirname(BUNDLE), "campaign-files")
        os.makedirs(root, exist_ok=True)
        target = os.path.join(root, sha)
        if not os.path.isfile(target):  # another worker process on the same directory may have it
            fd, tmp = tempfile.mkstemp(dir=root)
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.chmod(tmp, 0o755 if folder == "bin" else 0o644)
            os.replace(tmp, target)
        _written[sha] = target
        return target


def run_task(run: dict, fmus: dict[str, str], valve_items: dict, h: float, v_stop: float, coupling: str,
             brake: str, rollout: str = "python") -> dict:
    """One run's results row (campaign_run.run_one): `run` the fields of campaign_spec.Run,
    `fmus` the SHA-256 of the valve FMU ("valve"), the wheel FMU ("wheel") and, when the
    spec needs one, the brake FMU ("brake": AircraftBrake.fmu of a port campaign with the
    pythonfmu models, MainGearBrake.fmu of brake = "fmu") and the compiled rollout
    ("rollout", for rollout = "compiled": campaign_run.run_compiled)."""
    code = _code()
    spec = sys.modules["campaign_spec"]
    if rollout == "compiled":
        files = {role: shipped_file(fmus[role], "bin" if role in BINARIES else "fmus")
                 for role in ("valve", "brake", "rollout")}
        return code.run_compiled(spec.Run(**run), files["valve"], files["brake"], valve_items, h, v_stop,
                                 files["rollout"], coupling)
    paths = {role: fmu_dir(sha) for role, sha in fmus.items() if role not in BINARIES}
    return code.run_one(spec.Run(**run), paths["valve"], paths["wheel"], valve_items, h, v_stop, coupling=coupling,
                        brake_fmu=paths.get("brake"), brake=brake)
