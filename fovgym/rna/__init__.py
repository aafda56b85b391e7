"""RNA regions: the paper's analytic construction, the exact region, and RNARegion."""

from fovgym.rna.analytic import analytic_rna
from fovgym.rna.exact import exact_rna
from fovgym.rna.region import RNARegion, raster_offsets

__all__ = ["RNARegion", "analytic_rna", "exact_rna", "raster_offsets"]
