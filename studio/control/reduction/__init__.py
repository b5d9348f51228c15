"""Controller reduction: a design's R and S at a lower degree, its keep held on every model."""
