"""results.json: the root record of a solve, its one writer and its one reader (the validator).

The records themselves live in :mod:`studio.model`; this layer adds the problem and the
provenance around them and turns the whole into the results.json text and back.
"""

from studio.results.record import ResultsRecord, dump_results, read_results

__all__ = ["ResultsRecord", "dump_results", "read_results"]
