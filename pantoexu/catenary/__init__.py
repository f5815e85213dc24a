"""The catenary as a finite element model: beam matrices, mesh, assembly, statics."""
