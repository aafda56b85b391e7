"""RNA regions: the paper's analytic construction, the exact region, and RNARegion."""

from fovgym.rna.region import RNARegion

__all__ = ["RNARegion"]
