//! Mesh file I/O (being written).
