"""Case files: TOML in, typed and validated dataclasses out.

Every field is checked when the file is read. A fault raises :class:`CaseError`, whose
one-line message names the file, the field, the value found and what is allowed; the
command line turns it into exit code 2.

The package, one concern a module: :mod:`.schema` (the dataclasses and their bounds),
:mod:`.fields` (typed fields of a TOML table), :mod:`.reader` (a document into a Case),
:mod:`.checks` (what involves several fields), :mod:`.writer` (a Case back into its
document) and :mod:`.vary` (a case changed by the dotted paths of its fields).

Example
-------
>>> from pantoexu.case import load_case
>>> case = load_case("tests/data/short_straight.toml")
>>> case.catenary.contact_wire.tension_N, case.run.speed_kmh
(22000.0, 300.0)
"""
from .checks import check_installation, check_start, wave_speed_mps
from .reader import load_case, parse_case, read_case_data
from .schema import (DIRECTIONS, MAX_INSTALLATION_ERROR_MM, MIN_PANTOGRAPH_SPACING_M, RIGID, SPECTRA, TUBE,
                     WAVE_SPEED_WARNING_FRACTION, BaseExcitation, Case, CaseError, CatenarySpec, ContactSpec,
                     Anchoring, Droppers, HeadSpec, HeightProfile, HeightPSD, Installation, MessengerSupport, MidpointAnchor, MotionPSD, MotionTable, PantographSpec, PantographStage, PointMass, RunSpec, Stitch, Tensioning,
                     Section, Segment, SineMotion, StaggerRange, SteadyArm, SupportOverride, TrackSpec, TrackTable,
                     Wear, Wire, WindSpec, short)
from .vary import check_case, set_field, train_data, vary, with_pantograph_offsets, with_strip_pair
from .writer import case_data, document

CaseError.__module__ = __name__  # the name users catch it by, and tracebacks show

__all__ = ["DIRECTIONS", "MAX_INSTALLATION_ERROR_MM", "MIN_PANTOGRAPH_SPACING_M", "RIGID", "SPECTRA", "TUBE",
           "WAVE_SPEED_WARNING_FRACTION", "BaseExcitation", "Case", "CaseError", "CatenarySpec", "ContactSpec",
           "Anchoring", "Droppers", "Installation", "MessengerSupport", "MidpointAnchor", "MotionPSD", "MotionTable", "HeadSpec", "HeightProfile", "HeightPSD", "PantographSpec", "PantographStage", "PointMass", "Stitch", "Tensioning", "Wear",
           "RunSpec",
           "Section", "Segment", "SineMotion", "StaggerRange", "SteadyArm", "SupportOverride", "TrackSpec",
           "TrackTable", "Wire", "WindSpec", "case_data", "check_case", "check_installation", "check_start",
           "document", "load_case", "parse_case", "read_case_data", "set_field", "short", "train_data", "vary", "with_strip_pair",
           "wave_speed_mps", "with_pantograph_offsets"]
