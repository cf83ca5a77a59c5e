"""``aprim repair``: from a refuted mission to a minimum-cost set of table edits that proves.

``repair(mission)`` returns a :class:`RepairResult` (status, edits, the check of the repaired
text, the minimality answer); see docs/repair.md.
"""

from repair.api import EditReason, RepairResult, RepairStatus, repair
from repair.edits import Costs, Edit, EditKind, parse_costs

__all__ = ["Costs", "Edit", "EditKind", "EditReason", "RepairResult", "RepairStatus",
           "parse_costs", "repair"]
