"""The scene a trace sees: meshes, instances, virtual sensors, the BVH, and exact triangle geometry."""
