"""RNA regions: the paper's analytic construction, the exact region, the conservative
region that provably holds the exact one, and RNARegion (their common interface)."""

from fovgym.geometry.rna.analytic import analytic_rna
from fovgym.geometry.rna.conservative import conservative_rna
from fovgym.geometry.rna.exact import exact_rna
from fovgym.geometry.rna.region import RNARegion, raster_offsets

__all__ = ["RNARegion", "analytic_rna", "conservative_rna", "exact_rna", "raster_offsets"]
