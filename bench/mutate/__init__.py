"""Mutation testing of a scenario suite: does the suite fail a wrong firmware?

``bench mutate`` changes the firmware one small way at a time (a mutant), runs the suite on
each mutant and counts the mutants the suite kills (see :mod:`bench.mutate.session`). The
Python mutants are of the reference controller (``bench/controller/*.py``), loaded as a fresh
pure-Python package per mutant (:mod:`bench.mutate.package`) and run as the firmware
``python:bench.mutate.firmware:make_mutant``; the C mutants are of a C firmware's sources, all
compiled into one library whose active mutant is picked per run (:mod:`bench.mutate.c_build`),
after comma.ai opendbc's safety mutation tests.

Why not mutmut or cosmic-ray: both judge a mutant by a test command's exit status (mutmut by
pytest node), so neither can stop a mutant at its first failed scenario and name the check that
killed it, and both swap the mutated code in through the module files on disk (cosmic-ray
rewrites the file; mutmut copies the tree and adds trampolines), which a mypyc-compiled module
ignores. Their mutant ids are operator occurrence counts, which shift with any edit above them.

Modules: :mod:`~bench.mutate.model` (the data), :mod:`~bench.mutate.python_ops` and
:mod:`~bench.mutate.c_ops` (the operators), :mod:`~bench.mutate.discover` (which mutants),
:mod:`~bench.mutate.package` and :mod:`~bench.mutate.firmware` (a Python mutant as a firmware),
:mod:`~bench.mutate.c_build` (the C mutation build), :mod:`~bench.mutate.reach` (which scenario
reaches which line), :mod:`~bench.mutate.costs` (order and budgets), :mod:`~bench.mutate.pool`
and :mod:`~bench.mutate.worker` (running), :mod:`~bench.mutate.equivalent` and
:mod:`~bench.mutate.matrix` (the verdicts), :mod:`~bench.mutate.cli`.
"""

from bench.mutate.model import OPERATORS, Mutant, Outcome, Verdict

__all__ = ["OPERATORS", "Mutant", "Outcome", "Verdict"]
