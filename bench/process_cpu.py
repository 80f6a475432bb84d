"""What a distributed run's processes cost, from the launcher's RUN/logs/processes.csv (one row
per process: world, monitor, planner-N, launcher). Shared by the distributed benchmarks
(distributed_ab.sh, distributed_scaling.sh, delivery_floor.sh, security_cost.sh), which import it
from the bench directory."""
import csv


def process_cpu(run_dir):
    """(the CPU seconds of every process together, {kind: CPU seconds}): the kinds are the rows'
    names, every planner-N summed as "planners"; world, planners and monitor always present."""
    by = {"world": 0.0, "planners": 0.0, "monitor": 0.0}
    with open(f"{run_dir}/logs/processes.csv", newline="") as f:
        for r in csv.DictReader(f):
            kind = "planners" if r["name"].startswith("planner-") else r["name"]
            by[kind] = by.get(kind, 0.0) + float(r["cpu_s"])
    return sum(by.values()), by
