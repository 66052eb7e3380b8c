"""The arm-less table the session tests converse on (see :mod:`leracs.experiments.table_rig`)."""

from leracs.experiments.table_rig import TableInterpreter, TableRig, table_service

__all__ = ["TableInterpreter", "TableRig", "table_service"]
