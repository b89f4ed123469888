"""The coupled engine: SUMO traffic, train physics and the DC power network, each step.

    from netsim.engine import RunOptions, run_scenario
    result = run_scenario("timetables/tiny.yaml", RunOptions(out_dir=Path("out/tiny")))

Modules: ``model`` (one compile step), ``slots`` (trains entering and leaving),
``stops`` (scheduled stops), ``loop`` (the step), ``record`` + ``sinks`` (what each step
hands on), ``profile`` (voltage along the tracks), ``tally`` + ``summary`` (summary.json),
``run`` (a whole run), ``report`` (the table and progress bar).
"""

from typing import TYPE_CHECKING

from netsim.lazy import lazy_attributes

if TYPE_CHECKING:
    from netsim.engine.loop import Engine
    from netsim.engine.model import RunModel, compile_run
    from netsim.engine.record import StepRecord
    from netsim.engine.run import RunOptions, RunResult, run_model, run_scenario
    from netsim.engine.sinks import ListSink, ParquetSink, RunOutcome, Sink

#: where each public name lives: ``import netsim.engine`` (or one of its light modules,
#: ``record``, ``sinks``: the service's line process reads only those) loads none of the
#: loop's (the compiled kernels import numba, ~1 s); the first use of a name imports it
_HOME = {
    "Engine": "loop",
    "RunModel": "model",
    "compile_run": "model",
    "StepRecord": "record",
    "RunOptions": "run",
    "RunResult": "run",
    "run_model": "run",
    "run_scenario": "run",
    "ListSink": "sinks",
    "ParquetSink": "sinks",
    "RunOutcome": "sinks",
    "Sink": "sinks",
}


__getattr__ = lazy_attributes(__name__, _HOME, globals())


__all__ = [
    "Engine",
    "ListSink",
    "ParquetSink",
    "RunModel",
    "RunOptions",
    "RunOutcome",
    "RunResult",
    "Sink",
    "StepRecord",
    "compile_run",
    "run_model",
    "run_scenario",
]
