#!/usr/bin/env python3
"""The peers' side of `scripts/bench-vs-peers.sh`: the jobs `examples/bench_peers.rs` times,
done with what a user would pick instead, timed the same way, one JSON line each on stdout.

    bench_peers.py best-fit              numpy's SVD solution and scipy's Rotation.align_vectors
    bench_peers.py fk STATION.json       Pinocchio on the IRB 2400 (q and tool from the station's line)
    bench_peers.py poll ADDRESS N        pymodbus reading the same registers as the station's poll
    bench_peers.py table FILE            the table of ratios of the JSON lines in FILE

The best-fit data are those of `scripts/bestfit_numpy.py` (1,000,000 pairs, same placement,
motion and noise); its `best_fit` is the numpy solution timed here.
"""

import json
import os
import statistics
import struct
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bestfit_numpy import best_fit, make_pairs  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def emit(**fields):
    print(json.dumps(fields), flush=True)


def time_runs(runs, f):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return times


def best_fit_job():
    import scipy
    from scipy.spatial.transform import Rotation

    nominal, measured, _, true_t = make_pairs()
    n = len(nominal)

    result = {}
    times = time_runs(20, lambda: result.update(numpy=best_fit(nominal, measured)))
    r, t = result["numpy"]
    emit(job="best_fit", who=f"numpy {np.__version__} SVD", pairs=n,
         median_s=statistics.median(times), best_s=min(times),
         translation_error_mm=float(np.abs(t - true_t).max()))

    def align():
        mean_n = nominal.mean(axis=0)
        mean_m = measured.mean(axis=0)
        rot, _ = Rotation.align_vectors(measured - mean_m, nominal - mean_n)
        result["scipy"] = (rot.as_matrix(), mean_m - rot.apply(mean_n))

    times = time_runs(20, align)
    r, t = result["scipy"]
    emit(job="best_fit", who=f"scipy {scipy.__version__} Rotation.align_vectors", pairs=n,
         median_s=statistics.median(times), best_s=min(times),
         translation_error_mm=float(np.abs(t - true_t).max()))


def fk_job(station_line):
    import pinocchio as pin

    station = json.loads(station_line)
    q = np.array(station["q"])
    tool = np.array(station["tool"])
    tool_se3 = pin.SE3(tool[:3, :3], tool[:3, 3] / 1000.0)
    model = pin.buildModelFromUrdf(os.path.join(ROOT, "config/robots/abb_irb2400.urdf"))
    data = model.createData()
    frame = model.getFrameId("tool0")

    def fk():
        pin.forwardKinematics(model, data, q)
        return pin.updateFramePlacement(model, data, frame) * tool_se3

    calls = 20_000
    batches = time_runs(15, lambda: [fk() for _ in range(calls)])
    per_call = [b / calls for b in batches]
    m = fk().homogeneous
    ours = np.array(station["matrix_mm"])
    diff_m = float(np.abs(m[:3, 3] - ours[:3, 3] / 1000.0).max())
    diff_r = float(np.abs(m[:3, :3] - ours[:3, :3]).max())
    emit(job="fk", who=f"Pinocchio {pin.__version__} (Python)", median_s=statistics.median(per_call),
         best_s=min(per_call), position_difference_m=diff_m, rotation_difference=diff_r)


def poll_job(address, count):
    import pymodbus
    from pymodbus.client import ModbusTcpClient

    host, port = address.rsplit(":", 1)
    client = ModbusTcpClient(host, port=int(port), timeout=1)
    client.connect()
    # pymodbus 3.10 names the unit `device_id`, older 3.x `slave`.
    try:
        client.read_input_registers(0, count=12, device_id=1)
        unit = {"device_id": 1}
    except TypeError:
        unit = {"slave": 1}

    def poll():
        reply = client.read_input_registers(0, count=12, **unit)
        if reply.isError() or len(reply.registers) != 12:
            raise RuntimeError(f"bad reply {reply}")
        words = struct.pack(">12H", *reply.registers)
        return [np.radians(v) for v in struct.unpack(">6f", words)]

    for _ in range(100):
        poll()
    times = time_runs(count, poll)
    client.close()
    emit(job="poll", who=f"pymodbus {pymodbus.__version__} ModbusTcpClient", polls=count,
         median_s=statistics.median(times), mean_s=sum(times) / count, best_s=min(times))


def table(path):
    """The markdown table of the JSON lines in `path`: per job, each peer's median against
    the station's (ratio > 1: the station is faster)."""
    with open(path) as f:
        lines = [json.loads(line) for line in f if line.strip()]
    names = {"best_fit": "best-fit, 1,000,000 pairs", "fk": "FK IRB 2400 + tool, one pose",
             "poll": "Modbus TCP poll, 12 input registers (6 f32 joints)"}
    print("| job | station (median) | peer | peer (median) | ratio |")
    print("|---|---|---|---|---|")
    for job, name in names.items():
        ours = [line for line in lines if line["job"] == job and line["who"] == "teach-station"]
        peers = [line for line in lines if line["job"] == job and line["who"] != "teach-station"]
        if not ours:
            continue
        for peer in peers:
            ratio = peer["median_s"] / ours[0]["median_s"]
            print(f"| {name} | {fmt(ours[0]['median_s'])} | {peer['who']} | "
                  f"{fmt(peer['median_s'])} | **{ratio:.1f}x** |")


def fmt(seconds):
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds / 1e-9:.3g} ns"


if __name__ == "__main__":
    job = sys.argv[1] if len(sys.argv) > 1 else ""
    if job == "best-fit":
        best_fit_job()
    elif job == "fk":
        fk_job(sys.argv[2])
    elif job == "table":
        table(sys.argv[2])
    elif job == "poll":
        poll_job(sys.argv[2], int(sys.argv[3]))
    else:
        sys.exit("usage: bench_peers.py best-fit | fk STATION_JSON | poll ADDRESS N | table FILE")
