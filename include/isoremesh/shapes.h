//! \file shapes.h
//! Procedural test meshes with known topology, so that tests, benchmarks and the CLI's
//! `generate` command stand alone without external model files.
//!
//! Every shape is a manifold, consistently oriented mesh (counter-clockwise seen from outside, so
//! closed shapes have positive signed volume) without degenerate faces or unreferenced vertices.
//! Invalid parameters throw isoremesh::InvalidOptions naming the shape and the parameter.
#pragma once

#include <cstdint>
#include <functional>

#include "isoremesh/mesh.h"
#include "isoremesh/vec3.h"

namespace isoremesh::shapes {

//! The subdivided icosahedron projected onto a sphere around the origin: genus 0,
//! 10·4^k + 2 vertices and 20·4^k faces. \pre 0 <= subdivisions <= 10, radius > 0.
TriangleMesh icosphere(int subdivisions, double radius = 1.0);

//! The torus around the z axis with major radius R and minor radius r, sampled on a regular
//! nu × nv grid of its angles: genus 1, nu·nv vertices, 2·nu·nv faces. \pre R > r > 0, nu, nv >= 3.
TriangleMesh uv_torus(double major_radius, double minor_radius, int nu, int nv);

//! A smooth closed surface of the given genus: a row of `genus` tori, each touching the next,
//! blended by a smooth minimum of their distance functions and extracted by marching_tetrahedra
//! (genus 0 gives a sphere). `resolution` is the number of grid cells across one ring's diameter.
//! \pre 0 <= genus <= 16, 8 <= resolution <= 1000.
TriangleMesh genus_surface(int genus, int resolution = 40);

//! The side of a cylinder around the z axis, z in [-height/2, height/2], without caps: an open
//! surface with two boundary loops; `segments` vertices around, `rings` quad rows along z.
//! Outside is away from the axis. \pre radius, height > 0, segments >= 3, rings >= 1.
TriangleMesh open_cylinder(double radius, double height, int segments, int rings);

//! A closed cylinder: the side of open_cylinder plus two flat caps, each triangulated with
//! `cap_rings` concentric rings around a centre vertex (1 gives a pure fan of needles; 0 picks
//! rings about as wide as the side's cells). The two rims are 90° creases. \pre as for
//! open_cylinder, cap_rings >= 0.
TriangleMesh capped_cylinder(double radius, double height, int segments, int rings, int cap_rings = 0);

//! The surface of the cube [-1, 1]^3, each face an n × n grid of quads split into triangles:
//! 6n² + 2 vertices, 12n² faces, 8 corners and 12 crease lines. \pre 1 <= n <= 1000.
TriangleMesh cube(int subdivisions_per_edge);

//! A flat plate in the z = 0 plane, normal +z: a row of `holes` unit square cells, each with a
//! round hole of radius 0.25 in its middle, so the surface is a disk with `holes` holes
//! (1 + holes boundary loops). Each cell side has `resolution` edges. holes = 0 gives a plain
//! triangulated unit square. \pre 0 <= holes <= 64, 4 <= resolution <= 1000.
TriangleMesh disk_with_holes(int holes, int resolution = 16);

//! A square plate of side `size` (centred at the origin, z = 0, normal +z) with a round hole of
//! radius `hole_radius` in its middle: an open surface with two boundary loops. Each side has
//! `resolution` edges. \pre 0 < hole_radius < 0.45·size, 4 <= resolution <= 1000.
TriangleMesh plane_with_hole(double size = 1.0, double hole_radius = 0.25, int resolution = 16);

//! The flat square [0, size]² (z = 0, normal +z) triangulated badly on purpose: the lower half
//! is a strip of `needles` pairs of long thin triangles, the upper half a fan of `needles`
//! slivers around one apex of valence needles + 3. For tracer and resampling stress tests.
//! \pre 2 <= needles <= 100000, size > 0.
TriangleMesh skinny_plane(int needles = 64, double size = 1.0);

//! The vertices and faces of b appended to those of a (b's indices shifted). Vertex properties
//! present in both are concatenated. \throw InvalidInput if a property is present in only one.
TriangleMesh concatenate(const TriangleMesh& a, const TriangleMesh& b);

//! Two disjoint components: icosphere(3) of radius 1 at the origin and a torus (R = 1,
//! r = 0.3) centred at (3.5, 0, 0).
TriangleMesh two_components();

//! A scan-like genus-1 surface: the zero set of a torus (R = 1, r = 0.4) with random smooth
//! bumps and dents, extracted by marching_tetrahedra (so its triangles are as irregular as a
//! scan's), in the spirit of the paper's "Bumpy Torus" (Figure 9). The grid is sized for about
//! `target_vertices` vertices (within a few percent). The same seed gives the same mesh.
//! \pre 2000 <= target_vertices <= 20'000'000.
TriangleMesh bumpy_torus(int target_vertices = 50'000, std::uint64_t seed = 1);

//! Extracts the zero set of f (negative inside) by marching tetrahedra: the box [lo, hi] is
//! covered by cubic cells, `resolution` along its longest side (the grid is centred on the box
//! and may overhang it by less than one cell), each cell split into six tetrahedra along its
//! main diagonal (Kuhn), so neighbouring cells agree on their shared faces. The result is the
//! level set of the piecewise-linear interpolant: a manifold oriented with f increasing
//! outwards, closed if f > 0 on the grid's boundary. Vertices are shared by lattice edge and
//! kept at least 1% of the edge away from its ends, so no face is degenerate; samples with
//! f == 0 count as outside. \pre lo < hi componentwise, 1 <= resolution <= 2000, f finite.
TriangleMesh marching_tetrahedra(const std::function<double(const Vec3&)>& f, const Vec3& lo, const Vec3& hi,
                                 int resolution);

}  // namespace isoremesh::shapes
