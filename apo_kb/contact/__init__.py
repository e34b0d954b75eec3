"""Contact geometry: point contacts → feasible cones → subspaces → triplets and sextuplets."""

from apo_kb.contact.analysis import (
    AnalysisBatch,
    ContactAnalysis,
    ContactSet,
    analyse,
    analyse_batch,
)
from apo_kb.contact.cone import TranslationAnalysis, analyse_translation
from apo_kb.contact.elements import cylinder_contacts, face_contacts
from apo_kb.contact.regions import REGIONS, TRIPLETS, region_name
from apo_kb.contact.rotation import RotationAnalysis, analyse_rotation
from apo_kb.contact.vectors import DegenerateGeometryError

__all__ = [
    "REGIONS",
    "TRIPLETS",
    "AnalysisBatch",
    "ContactAnalysis",
    "ContactSet",
    "DegenerateGeometryError",
    "RotationAnalysis",
    "TranslationAnalysis",
    "analyse",
    "analyse_batch",
    "analyse_rotation",
    "analyse_translation",
    "cylinder_contacts",
    "face_contacts",
    "region_name",
]
