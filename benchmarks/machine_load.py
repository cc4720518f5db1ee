"""What the benchmarks share about the machine they run on: the CPU every process of it has
used, and what this process's children have, so that a run can say how busy the machine
was meanwhile (the cores the others took) and be measured again when it was too busy."""
import os
import resource


def proc_busy_seconds():
    """CPU seconds all processes of the machine have used (user, nice, system, irq, softirq, steal)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (v[0] + v[1] + v[2] + v[5] + v[6] + (v[7] if len(v) > 7 else 0)) / os.sysconf("SC_CLK_TCK")


def children_cpu():
    """CPU seconds this process's finished children have used."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime
