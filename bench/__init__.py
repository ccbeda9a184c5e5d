"""Benchmarks of the generated MPC solvers against general QP solvers (``mpcgen bench``).

Modules, in the order data flows:

- :mod:`mpcgen.bench.record`: MPC problem sequences (parameter vectors) recorded from the
  closed-loop MuJoCo trot, or from a single-rigid-body closed loop when the simulation
  is not available; re-horizoning of a recording.
- :mod:`mpcgen.bench.qps`: the QP data of one parameter vector in every form a solver
  takes (full and reduced condensed QP, sparse QP in HPIPM's stage order).
- :mod:`mpcgen.bench.harness`: ours, compiled and timed in C (``bench_update.c``), code
  size, workspace size and callgrind instruction counts.
- :mod:`mpcgen.bench.others`: qpOASES, OSQP, DAQP, ProxQP and HPIPM on the same QPs.
- :mod:`mpcgen.bench.run`: the whole bench, ``results.json``, ``README.md`` and the plot.
"""
