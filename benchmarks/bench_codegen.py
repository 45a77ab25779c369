"""The generated continuous controller per 1 kHz cycle (issue 10 §5): C against the 2 µs target,
the generated Python against the reference controller.

Run: ``.venv/bin/python benchmarks/bench_codegen.py [--cycles N] [--json]``.

One cycle is the continuous controller of *both* arms of the carry task: for each arm the
generated step (forward kinematics, Jacobian, twist, s measured on the path, the profile and
the bias of eq. 6–7, the task-space law for position and orientation, Jdot qd, the LU solve,
recursive Newton–Euler, saturation), on the handover step t3 where both arms move, from a
configuration halfway along each path. The supervisor (printed separately, by
:mod:`codegen.c_printer`) is not in this figure.

Rows, all in one process on one pinned core:

- ``C, loop in C``: the generated step called from a C loop (compiled into the cffi wrapper),
  so that the figure is the step's own cost;
- ``C, loop in C, synchronised``: the same two steps as a synchronised step runs them: the
  common reference's ``<prefix>_advance`` (SPEC §2.4), each arm's reference from it
  (``<prefix>_group_reference``) and the step with that reference (``MODE_REFERENCE``), the
  arms measured halfway along the common scale;
- ``C, one cffi call per arm``: the same step called from Python through cffi (API mode),
  structs prepared: the call overhead shows as the difference;
- ``C, adapter``: :meth:`GeneratedController.event_torque`, which also fills the inputs from
  numpy and reads the torques back (what the runner would pay);
- ``Python, generated``: the printed Python step, structs prepared;
- ``Python, reference``: the reference pipeline of ``eventplan.controller.law`` (arm_state,
  measure, event_reference, task_acceleration, arm_torque).

The Python rows' ratio (reference over generated) is measured in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from codegen.build import build_unit
from codegen.controller_c import print_controller_c
from codegen.controller_program import MODE_REFERENCE
from eventplan.controller.back_to_back import carry_steps, path_configurations
from eventplan.controller.generated import (
    GeneratedController,
    GroupState,
    arm_step_data,
    describe,
    sync_group_data,
)
from eventplan.controller.law import arm_state, arm_torque, event_reference, task_acceleration
from eventplan.controller.sync import GroupReference, advance, start_group
from eventplan.experiment.world_setup import world_config
from eventplan.task import load_task
from verification.sim.scenarios import controller_model

TARGET_US = 2.0

_LOOP = """
double bench_cycles(int n, const {p}_load *loads, const {p}_step_data *steps,
                    const {p}_inputs *inputs, {p}_outputs *outputs)
{{
    int k, a;
    double acc = 0.0;
    for (k = 0; k < n; ++k) {{
        for (a = 0; a < 2; ++a) {{
            {p}_step(a, &loads[a], &steps[a], &inputs[a], &outputs[a]);
            acc += outputs[a].tau[0];
        }}
    }}
    return acc;
}}

double bench_sync_cycles(int n, const {p}_load *loads, const {p}_step_data *steps,
                         {p}_inputs *inputs, {p}_outputs *outputs,
                         const {p}_group_data *g, const {p}_group_state *prev,
                         const double *progress, const double *rates, {p}_group_state *next)
{{
    int k, a;
    double acc = 0.0;
    double ref[3];
    for (k = 0; k < n; ++k) {{
        (void){p}_advance(g, prev, progress, rates, 2, next);
        for (a = 0; a < 2; ++a) {{
            (void){p}_group_reference(g, next, a, ref);
            inputs[a].ref_s = ref[0];
            inputs[a].ref_v = ref[1];
            inputs[a].ref_a = ref[2];
            {p}_step(a, &loads[a], &steps[a], &inputs[a], &outputs[a]);
            acc += outputs[a].tau[0];
        }}
    }}
    return acc;
}}
"""


def _best(fn, n: int, repeats: int = 50) -> float:
    """The best of ``repeats`` timings of ``fn(n)``, per call of the inner unit [s].

    The minimum, not the mean: on a shared machine the other processes only ever add time.
    """
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn(n)
        best = min(best, (time.perf_counter() - start) / n)
    return best


def measure(cycles: int) -> dict[str, float]:
    """Time the rows of the table.

    Parameters
    ----------
    cycles : int
        Cycles per timing of the C rows (the Python rows use a fiftieth).

    Returns
    -------
    dict
        Seconds per two-arm cycle for each row.
    """
    task = load_task("carry")
    config = world_config(task)
    models = [controller_model(config, i) for i in range(2)]
    names = [arm.name for arm in task.arms]
    steps = [s for s in carry_steps(task) if s.transition == "t3"]
    steps.sort(key=lambda s: s.arm)
    assert [s.arm for s in steps] == [0, 1]
    qs = [path_configurations(models[s.arm], s.path, task.arms[s.arm].ik_config)[5]
          for s in steps]
    qds = [np.full(6, 0.1), np.full(6, -0.1)]
    folder = Path(tempfile.mkdtemp(prefix="bench-codegen-"))
    c = GeneratedController(models, names, "c", folder)
    py = GeneratedController(models, names, "python", folder)

    # the C step in a C loop: a second build of the same unit with the loop in the wrapper
    sources = print_controller_c(describe(models, names, name="bench"))
    p = sources.prefix
    ffi, lib = build_unit(sources, folder / "loop", wrapper_source=_LOOP.format(p=p),
                          wrapper_cdef=f"double bench_cycles(int n, const {p}_load *loads, "
                                       f"const {p}_step_data *steps, const {p}_inputs *inputs, "
                                       f"{p}_outputs *outputs);\n"
                                       f"double bench_sync_cycles(int n, const {p}_load *loads, "
                                       f"const {p}_step_data *steps, {p}_inputs *inputs, "
                                       f"{p}_outputs *outputs, const {p}_group_data *g, "
                                       f"const {p}_group_state *prev, const double *progress, "
                                       f"const double *rates, {p}_group_state *next);")
    loads, cstructs = ffi.new(f"{p}_load[2]"), ffi.new(f"{p}_step_data[2]")
    inputs, outputs = ffi.new(f"{p}_inputs[2]"), ffi.new(f"{p}_outputs[2]")
    for a, step in enumerate(steps):
        target = c._step_struct(step.path, step.gains, step.bias)
        ffi.memmove(ffi.addressof(cstructs, a), target, ffi.sizeof(f"{p}_step_data"))
        ffi.memmove(ffi.addressof(loads, a), c.loads[a], ffi.sizeof(f"{p}_load"))
        for i in range(6):
            inputs[a].q[i], inputs[a].qd[i] = float(qs[a][i]), float(qds[a][i])
        inputs[a].mode = 0
    lib.bench_cycles(10, loads, cstructs, inputs, outputs)
    assert all(outputs[a].flags & 63 == 0 for a in range(2))
    rows: dict[str, float] = {}
    rows["C, loop in C"] = _best(lambda n: lib.bench_cycles(n, loads, cstructs, inputs, outputs),
                                 cycles)

    # the synchronised step: the common reference, then each arm's step on its reference
    row = task.events["t3"]
    group = start_group("t3", [s.path for s in steps], row.limits)
    half = 0.5 * group.action.l_max
    group = GroupReference(action=group.action, profile=group.profile, c=half,
                           c_dot=0.5 * row.limits.v_max, c_ddot=0.0, capped=False)
    measured = np.array([k * (half + 0.01) for k in group.action.ratios])
    rates = np.array([k * 0.5 * row.limits.v_max for k in group.action.ratios])
    g = ffi.new(f"{p}_group_data *")
    ffi.memmove(g, c.group_struct(sync_group_data(group, row.gains, row.bias, 1e-3)),
                ffi.sizeof(f"{p}_group_data"))
    prev, nxt = ffi.new(f"{p}_group_state *"), ffi.new(f"{p}_group_state *")
    prev.c, prev.c_dot, prev.pacer = group.c, group.c_dot, -1
    progress_c, rates_c = ffi.new("double[2]", measured.tolist()), ffi.new("double[2]",
                                                                         rates.tolist())
    sync_inputs, sync_outputs = ffi.new(f"{p}_inputs[2]"), ffi.new(f"{p}_outputs[2]")
    ffi.memmove(sync_inputs, inputs, ffi.sizeof(f"{p}_inputs") * 2)
    for a in range(2):
        sync_inputs[a].mode = MODE_REFERENCE
    lib.bench_sync_cycles(10, loads, cstructs, sync_inputs, sync_outputs, g, prev, progress_c,
                          rates_c, nxt)
    assert all(sync_outputs[a].flags & 63 == 0 for a in range(2))
    expected = advance(group, measured, rates, row.gains, row.bias, 1e-3)
    generated = c.advance(c.group_struct(sync_group_data(group, row.gains, row.bias, 1e-3)),
                          GroupState(group.c, group.c_dot, 0.0, False, -1, (0.0, 0.0, 0.0)),
                          measured, rates)
    assert (nxt.c, nxt.c_dot, bool(nxt.capped)) == (expected.c, expected.c_dot,
                                                    expected.capped) == (
        generated.c, generated.c_dot, generated.capped)
    rows["C, loop in C, synchronised (advance + 2 steps)"] = _best(
        lambda n: lib.bench_sync_cycles(n, loads, cstructs, sync_inputs, sync_outputs, g, prev,
                                        progress_c, rates_c, nxt), cycles)

    # the C step, one cffi call per arm
    c_step = c.backend.step
    c_args = [(a, c.loads[a], c._step_struct(s.path, s.gains, s.bias), c.backend.new("inputs"),
               c.backend.new("outputs")) for a, s in enumerate(steps)]
    for a, (_, _, _, inp, _) in enumerate(c_args):
        for i in range(6):
            inp.q[i], inp.qd[i] = float(qs[a][i]), float(qds[a][i])

    def cffi_calls(n: int) -> None:
        for _ in range(n):
            for args in c_args:
                c_step(*args)
    rows["C, one cffi call per arm"] = _best(cffi_calls, cycles)

    def adapter(n: int) -> None:
        for _ in range(n):
            for a, s in enumerate(steps):
                c.event_torque(a, s.path, s.gains, s.bias, qs[a], qds[a])
    rows["C, adapter (numpy in, numpy out)"] = _best(adapter, max(cycles // 10, 10), 10)

    # the generated Python step, structs prepared
    module = py.backend
    py_args = []
    for a, s in enumerate(steps):
        inp = module.new("inputs")
        for i in range(6):
            inp.q[i], inp.qd[i] = float(qs[a][i]), float(qds[a][i])
        py_args.append((a, py.loads[a], py._step_struct(s.path, s.gains, s.bias), inp,
                        module.new("outputs")))
    py_step = module.step

    def generated_python(n: int) -> None:
        for _ in range(n):
            for args in py_args:
                py_step(*args)
    rows["Python, generated"] = _best(generated_python, max(cycles // 50, 10), repeats=5)

    def reference(n: int) -> None:
        for _ in range(n):
            for a, s in enumerate(steps):
                state = arm_state(models[a], qs[a], qds[a])
                ref = event_reference(s.path, s.path.measure(state.position_m, state.rotation),
                                      s.bias)
                arm_torque(models[a], state, task_acceleration(s.path, ref, state, s.gains))
    reference(10)
    rows["Python, reference"] = _best(reference, max(cycles // 50, 10), repeats=5)
    # the same torques, so that the rows time the same computation
    for a, s in enumerate(steps):
        assert arm_step_data(s.path, s.gains, s.bias).has_segment
        state = arm_state(models[a], qs[a], qds[a])
        ref = event_reference(s.path, s.path.measure(state.position_m, state.rotation), s.bias)
        tau, _ = arm_torque(models[a], state, task_acceleration(s.path, ref, state, s.gains))
        got = np.array([outputs[a].tau[i] for i in range(6)])
        assert np.max(np.abs(got - tau)) <= 1e-12 * max(np.max(np.abs(tau)), 1.0)
    return rows


def main() -> None:
    """Run the benchmark and print the table (or ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=2000)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    rows = measure(args.cycles)
    ratio = rows["Python, reference"] / rows["Python, generated"]
    c_us = rows["C, loop in C"] * 1e6
    sync_us = rows["C, loop in C, synchronised (advance + 2 steps)"] * 1e6
    if args.json:
        print(json.dumps({"s_per_cycle": rows, "target_us": TARGET_US,
                          "c_meets_target": c_us <= TARGET_US,
                          "synchronised_c_meets_target": sync_us <= TARGET_US,
                          "reference_over_generated_python": ratio}, indent=2))
        return
    print(f"{'two-arm continuous controller, one 1 kHz cycle':<44} {'µs/cycle':>10}")
    for name, seconds in rows.items():
        print(f"{name:<44} {seconds * 1e6:>10.3f}")
    verdict = "meets" if c_us <= TARGET_US else "misses"
    print(f"\ngenerated C (loop in C): {c_us:.3f} µs per cycle, {verdict} the {TARGET_US:g} µs "
          f"target; cffi adds {(rows['C, one cffi call per arm'] * 1e6 - c_us) / 2:.3f} µs "
          "per call")
    verdict = "meets" if sync_us <= TARGET_US else "misses"
    print(f"synchronised step (common reference + both arms): {sync_us:.3f} µs per cycle, "
          f"{verdict} the target")
    print(f"reference / generated Python: {ratio:.2f}x "
          f"({'generated faster' if ratio > 1 else 'reference faster'})")


if __name__ == "__main__":
    main()
