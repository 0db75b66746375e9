"""The campaign's cluster: connecting to it, shipping the code and the FMUs, and checking that
every worker can run the rollouts before anything is submitted.

Nothing of the checkout need be on the cluster's machines: the cosim modules a rollout
needs and the FMUs go as one zip, the bundle (layout in cosim/campaign_worker.py), through
Dask's own upload plugins (distributed's SchedulerUploadFile and UploadFile, what
Client.upload_file registers). Those plugins stay registered on the scheduler: a worker that
joins later, or that its nanny starts again after it died, gets the bundle before it takes
a task, which a one-off Client.run or a file sent with each task would not give; and they
are part of distributed, so the scheduler and the workers can unpickle them without any
code of ours. The plugins are named by the bundle's content hash and registered as
idempotent: a campaign run again with the same code and FMUs leaves them as they are
instead of piling up copies.

Failures come back as ClusterError, one line that names what is missing.
"""
import hashlib
import importlib
import os
import sys
import types
import zipfile
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from dask.distributed import Client

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import campaign_worker  # noqa: E402

WAIT_FOR_WORKERS = 60.0  # s, for the first worker to join an external scheduler
PACKAGES = "numpy, fmpy 0.3.32, pythonfmu, dask and distributed of the client's versions"
ZIP_DATE = (2020, 1, 1, 0, 0, 0)  # fixed, so that the same contents give the same zip


class ClusterError(RuntimeError):
    """The cluster cannot run the campaign; the message is one line that says why."""


def _entry(name: str, data: bytes) -> tuple[zipfile.ZipInfo, bytes]:
    info = zipfile.ZipInfo(name, ZIP_DATE)
    # the FMUs are zips already; the sources compress
    info.compress_type = zipfile.ZIP_STORED if name.startswith("fmus/") else zipfile.ZIP_DEFLATED
    return info, data


def write_bundle(fmus: dict[str, str], out_dir: str) -> tuple[str, str, dict[str, str]]:
    """The bundle of the shipped cosim modules and the FMUs `fmus` (role -> path of the .fmu;
    the role "rollout" the compiled rollout's binary) written into out_dir: returns its
    path, the name of its entry module and the SHA-256 of each role's file."""
    shas, blobs = {}, {}
    for role, path in fmus.items():
        with open(path, "rb") as f:
            data = f.read()
        shas[role] = hashlib.sha256(data).hexdigest()
        folder = "bin" if role in campaign_worker.BINARIES else "fmus"
        blobs[f"{folder}/{shas[role]}"] = data
    for module in campaign_worker.SHIPPED:
        with open(os.path.join(HERE, module + ".py"), "rb") as f:
            blobs[f"cosim/{module}.py"] = f.read()
    with open(os.path.join(HERE, "campaign_worker.py"), "rb") as f:
        entry_source = f.read()
    content = hashlib.sha256(entry_source)
    for name in sorted(blobs):
        content.update(name.encode() + b"\0" + hashlib.sha256(blobs[name]).digest())
    entry = f"campaign_worker_{content.hexdigest()[:16]}"
    path = os.path.join(out_dir, entry + ".zip")
    if not os.path.exists(path):
        tmp = path + ".tmp"
        with zipfile.ZipFile(tmp, "w") as z:
            for name, data in [(entry + ".py", entry_source), *sorted(blobs.items())]:
                z.writestr(*_entry(name, data))
        os.replace(tmp, path)
    return path, entry, shas


def connect(scheduler: str | None, workers: int | None) -> "Client":
    """A client of the cluster at `scheduler`, or of a new LocalCluster with one worker
    process of one thread per core (or `workers`); ClusterError if the scheduler cannot be
    reached (within distributed.comm.timeouts.connect)."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler)
        except (OSError, TimeoutError) as e:
            raise ClusterError(f"cannot reach the Dask scheduler at {scheduler}: {one_line(e)}") from None
    n = workers or os.cpu_count() or 1
    return Client(LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None))


def ship(client: "Client", bundle: str, entry: str) -> types.ModuleType:
    """Register the bundle's upload on the scheduler and its workers, wait for a worker, and
    check that each can import the rollout's modules; returns the entry module (imported
    here from the bundle as well: the tasks name its run_task)."""
    from distributed.diagnostics.plugin import SchedulerUploadFile, UploadFile

    try:
        for plugin in (SchedulerUploadFile(bundle), UploadFile(bundle)):
            plugin.idempotent = True  # the name is the contents' hash: registered once is enough
            client.register_plugin(plugin, name=entry)
    except Exception as e:  # a scheduler or worker that cannot write or import the bundle
        raise ClusterError(f"the cluster did not take the campaign's code ({os.path.basename(bundle)}): "
                           f"{one_line(e)}") from None
    if bundle not in sys.path:
        sys.path.insert(0, bundle)
    module = importlib.import_module(entry)
    try:
        client.wait_for_workers(1, timeout=WAIT_FOR_WORKERS)
    except TimeoutError:
        raise ClusterError(f"no worker joined the scheduler {client.scheduler.address} within "
                           f"{WAIT_FOR_WORKERS:.0f} s") from None
    try:
        lacking = {w: said for w, said in client.run(module.check).items() if said is not None}
    except Exception as e:
        raise ClusterError(f"the workers could not run the campaign's check: {one_line(e)}") from None
    if lacking:
        worker, said = sorted(lacking.items())[0]
        others = f" (and {len(lacking) - 1} more workers)" if len(lacking) > 1 else ""
        raise ClusterError(f"worker {worker}{others} cannot run the rollouts: {said}; a worker needs the "
                           f"project's Python packages ({PACKAGES}), nothing of the checkout")
    return module


def one_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0] if text else ''}".rstrip(": ")
