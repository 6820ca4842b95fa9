"""Network surveys: the work unit (one file -> rows), executors (pool, dask), manifests and
the table (atomic Parquet/CSV, parts for --resume). The survey itself is `roadprofile.survey`.

The names an application needs are re-exported here (``from roadprofile.survey import
connect, write_table``); each module says what it holds.
"""

from roadprofile.lazy import lazy_package as _lazy_package

# public name -> module that defines it, imported on the name's first use (PEP 562): so that
# `roadprofile.survey.startup` can start the workers before any of them is imported
_EXPORTS = {
    "DASK_WORKER_CONFIG": "roadprofile.survey.executors",
    "connect": "roadprofile.survey.executors",
    "MANIFEST_COLUMNS": "roadprofile.survey.manifests",
    "COLUMNS": "roadprofile.survey.table",
    "US_COLUMNS": "roadprofile.survey.table",
    "read_table": "roadprofile.survey.table",
    "with_units": "roadprofile.survey.table",
    "write_table": "roadprofile.survey.table",
    "segment_rows": "roadprofile.survey.work",
    "survey_file": "roadprofile.survey.work",
}

__all__ = [
    "COLUMNS",
    "DASK_WORKER_CONFIG",
    "MANIFEST_COLUMNS",
    "connect",
    "read_table",
    "segment_rows",
    "US_COLUMNS",
    "survey_file",
    "with_units",
    "write_table",
]

_lazy_package(__name__, _EXPORTS, {})
