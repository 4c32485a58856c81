"""The symbolic engine: BDD product, fixpoints, minimal-cost lasso."""
