"""The oracle the core is checked against: a plain single-run loop and the paper's four control laws.

``tests/reference/loop.py`` is the sampled-data loop of one run, written
period by period with ``mj_step``, and ``tests/reference/controllers.py``
the computed-torque laws of eqs. (19)-(30) for one run, written as the paper
states them. Neither is used by the package: the core (the lockstep loop of
:mod:`nlhinf.loop.batch` and the stacked laws of :mod:`nlhinf.control.stacked`)
produces every number, and ``tests/loop/test_batch.py`` checks it against these.
They share with the core only what is not the loop or the law: the scenario,
the plant, the nominal model's M, N and C, the synthesis, the sensing model
and the tape.
"""
