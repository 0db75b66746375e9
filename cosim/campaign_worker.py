"""The entry of a campaign's tasks on the cluster: shipped, with the cosim modules a rollout
needs and the FMUs, in the campaign's bundle (cosim/campaign_cluster.py), a zip that Dask
places on the scheduler's and every worker's sys.path. Inside the bundle this module is
named campaign_worker_<hash of the bundle's contents>, so two versions of the code on one
cluster never take each other's entry.

It imports only the standard library at the top: the scheduler unpickles the task graph,
which names this module's run_task, and needs nothing else of the project. The rollout's
modules (campaign_run and what it imports) are imported from the bundle on first use in
each worker process; an FMU is extracted from the bundle once per worker process, into a
directory named by its SHA-256, and reused by every later task.

Bundle layout: campaign_worker_<hash>.py, cosim/<module>.py, fmus/<sha256> (the FMU files).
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
SHIPPED = ("campaign_run", "campaign_spec", "master", "brake_port", "antiskid_law", "Wheel")

_lock = threading.Lock()
_extracted: dict[str, str] = {}  # sha256 of an FMU -> the directory it is extracted to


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


def run_task(run: dict, fmus: dict[str, str], valve_items: dict, h: float, v_stop: float, coupling: str,
             brake: str) -> dict:
    """One run's results row (campaign_run.run_one): `run` the fields of campaign_spec.Run,
    `fmus` the SHA-256 of the valve FMU ("valve"), the wheel FMU ("wheel") and, when the
    spec needs one, the brake FMU ("brake": AircraftBrake.fmu of a port campaign with the
    pythonfmu models, MainGearBrake.fmu of brake = "fmu")."""
    code = _code()
    spec = sys.modules["campaign_spec"]
    paths = {role: fmu_dir(sha) for role, sha in fmus.items()}
    return code.run_one(spec.Run(**run), paths["valve"], paths["wheel"], valve_items, h, v_stop, coupling=coupling,
                        brake_fmu=paths.get("brake"), brake=brake)
