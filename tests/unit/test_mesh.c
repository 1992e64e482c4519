/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The mesh readers: each format, and the bad input each must refuse. */
#include "harness.h"

#include "mesh.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[] = "/tmp/drape-mesh-XXXXXX";

static const char *put(const char *name, const void *data, size_t size)
{
	static char path[256];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	FILE *f = fopen(path, "wb");
	fwrite(data, 1, size, f);
	fclose(f);
	return path;
}

static const char *put_text(const char *name, const char *text)
{
	return put(name, text, strlen(text));
}

/* Reads one file; returns the status, leaves counts and the error. */
static drape_status read1(const char *path, mesh *m, drape_error *e)
{
	mesh_init(m);
	mesh_file_stats fs;
	return mesh_read_file(m, path, 0, &fs, e);
}

TEST(obj_quads_are_triangulated_and_negative_indices_work)
{
	mesh m;
	drape_error e;
	const char *p = put_text("q.obj", "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\n"
	                                  "v 0 1 0\nvn 0 0 1\n"
	                                  "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
	                                  "f -4 -2 -1\n");
	CHECK(read1(p, &m, &e) == DRAPE_OK);
	CHECK(m.vertex_count == 4);
	CHECK(m.triangle_count == 3);
	CHECK(m.tri[0] == 0 && m.tri[1] == 1 && m.tri[2] == 2);
	CHECK(m.tri[6] == 0 && m.tri[7] == 2 && m.tri[8] == 3);
	mesh_free(&m);
	/* a UTF-8 byte order mark before the first vertex: still a vertex */
	p = put_text("bom.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\n"
	                        "f 1 2 3\n");
	CHECK(read1(p, &m, &e) == DRAPE_OK);
	CHECK(m.vertex_count == 3);
	CHECK(m.triangle_count == 1);
	mesh_free(&m);
}

TEST(obj_errors_name_file_and_line)
{
	mesh m;
	drape_error e;
	const char *p = put_text("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK(e.line == 3);
	CHECK_STR_CONTAINS(e.message, "NaN or infinite");
	CHECK_STR_CONTAINS(e.file, "nan.obj");
	mesh_free(&m);

	p = put_text("inf.obj", "v 0 0 0\nv 1e999 0 0\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK(e.line == 2);
	mesh_free(&m);

	p = put_text("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 7\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK(e.line == 5);
	CHECK_STR_CONTAINS(e.message, "beyond the 3 vertices");
	mesh_free(&m);

	p = put_text("junk.obj", "v 0 0 0\nv 1 x 0\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK(e.line == 2 && e.column > 0);
	CHECK_STR_CONTAINS(e.message, "three numbers");
	mesh_free(&m);

	p = put_text("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK(e.line == 4);
	mesh_free(&m);
}

TEST(degenerate_faces_are_skipped_and_counted)
{
	mesh m;
	drape_error e;
	const char *p =
	    put_text("deg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
	                        "f 1 2 3\nf 1 1 2\nf 1 2 4\n");
	mesh_init(&m);
	mesh_file_stats fs;
	CHECK(mesh_read_file(&m, p, 0, &fs, &e) == DRAPE_OK);
	CHECK(m.triangle_count == 1);
	CHECK(fs.degenerate == 2);
	mesh_free(&m);

	p = put_text("alldeg.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "no triangles");
	mesh_free(&m);
}

TEST(off_reads_polygons_and_reports_truncation)
{
	mesh m;
	drape_error e;
	const char *p =
	    put_text("t.off", "OFF\n# comment\n4 1 0\n0 0 0\n1 0 0\n"
	                      "1 1 0\n0 1 0\n4 0 1 2 3\n");
	CHECK(read1(p, &m, &e) == DRAPE_OK);
	CHECK(m.triangle_count == 2);
	mesh_free(&m);

	p = put_text("short.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "2 of 3 vertices");
	mesh_free(&m);

	p = put_text("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK(e.line == 6);
	CHECK_STR_CONTAINS(e.message, "out of range");
	mesh_free(&m);

	/* a face count short of the faces: refused at the first extra one */
	p = put_text("extra.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n"
	                          "3 0 1 2\n3 0 2 1\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK(e.line == 7);
	CHECK_STR_CONTAINS(e.message, "data after the last of the 1 faces");
	mesh_free(&m);

	p = put_text("nooff.off", "PLY\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "must start with 'OFF'");
	mesh_free(&m);
}

TEST(ply_ascii_and_both_binary_orders)
{
	mesh m;
	drape_error e;
	const char *p = put_text(
	    "a.ply", "ply\nformat ascii 1.0\ncomment x\nelement vertex 3\n"
	             "property float x\nproperty float y\nproperty float z\n"
	             "property uchar red\nelement face 1\n"
	             "property list uchar int vertex_indices\nend_header\n"
	             "0 0 0 255\n1 0 0 0\n0 1 0 0\n3 0 1 2\n");
	CHECK(read1(p, &m, &e) == DRAPE_OK);
	CHECK(m.triangle_count == 1);
	mesh_free(&m);
	/* one face more than the header counts */
	p = put_text("extra.ply",
	             "ply\nformat ascii 1.0\nelement vertex 3\n"
	             "property float x\nproperty float y\nproperty float z\n"
	             "element face 1\n"
	             "property list uchar int vertex_indices\nend_header\n"
	             "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "data after the last element");
	mesh_free(&m);

	for (int big = 0; big < 2; big++) {
		char buf[512];
		int n = snprintf(buf, sizeof buf,
		                 "ply\nformat %s 1.0\nelement vertex 3\n"
		                 "property double x\nproperty double y\n"
		                 "property double z\nelement face 1\n"
		                 "property list uchar uint vertex_indices\n"
		                 "end_header\n",
		                 big ? "binary_big_endian"
		                     : "binary_little_endian");
		double v[9] = {0, 0, 0, 2, 0, 0, 0, 3, 0};
		for (int i = 0; i < 9; i++) {
			unsigned char b[8];
			memcpy(b, &v[i], 8);
			for (int k = 0; k < 8; k++)
				buf[n++] = (char)b[big ? 7 - k : k];
		}
		buf[n++] = 3;
		for (uint32_t i = 0; i < 3; i++)
			for (int k = 0; k < 4; k++)
				buf[n++] = (char)(big ? (i >> (8 * (3 - k)))
				                      : (i >> (8 * k)));
		p = put(big ? "be.ply" : "le.ply", buf, (size_t)n);
		CHECK(read1(p, &m, &e) == DRAPE_OK);
		CHECK(m.triangle_count == 1);
		CHECK(m.xyz[3] == 2.0 && m.xyz[7] == 3.0);
		mesh_free(&m);
		/* the same file cut short */
		p = put("cut.ply", buf, (size_t)n - 3);
		CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
		CHECK_STR_CONTAINS(e.message, "ends early");
		mesh_free(&m);
	}
}

TEST(stl_ascii_and_binary)
{
	mesh m;
	drape_error e;
	const char *p = put_text(
	    "a.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
	             "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
	             "endsolid t\n");
	CHECK(read1(p, &m, &e) == DRAPE_OK);
	CHECK(m.triangle_count == 1);
	mesh_free(&m);

	unsigned char buf[84 + 100];
	memset(buf, 0, sizeof buf);
	buf[80] = 2;
	float tri[2][9] = {{0, 0, 0, 1, 0, 0, 0, 1, 0},
	                   {1, 0, 0, 1, 1, 0, 0, 1, 0}};
	for (int t = 0; t < 2; t++)
		memcpy(buf + 84 + 50 * t + 12, tri[t], 36);
	p = put("b.stl", buf, sizeof buf);
	CHECK(read1(p, &m, &e) == DRAPE_OK);
	CHECK(m.triangle_count == 2);
	CHECK(mesh_find_open_edges(&m, &e) == DRAPE_OK);
	/* the diagonal is shared once positions are welded */
	int open = 0;
	for (size_t t = 0; t < m.triangle_count; t++)
		open += __builtin_popcount(m.open_edges[t]);
	CHECK(open == 4);
	mesh_free(&m);

	p = put_text("x.stl", "neither\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "not an STL file");
	mesh_free(&m);
}

TEST(file_level_errors)
{
	mesh m;
	drape_error e;
	const char *p = put_text("empty.obj", "");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "empty");
	mesh_free(&m);

	p = put_text("m.xyz", "v 0 0 0\n");
	CHECK(read1(p, &m, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "unknown mesh format '.xyz'");
	mesh_free(&m);

	char missing[300];
	snprintf(missing, sizeof missing, "%s/none.obj", dir);
	CHECK(read1(missing, &m, &e) == DRAPE_E_IO);
	CHECK_STR_CONTAINS(e.message, "cannot open");
	CHECK(strcmp(e.file, missing) == 0);
	mesh_free(&m);

	CHECK(read1(dir, &m, &e) != DRAPE_OK);
	mesh_free(&m);
}

TEST(failed_file_leaves_mesh_as_before)
{
	mesh m;
	drape_error e;
	mesh_init(&m);
	const char *p =
	    put_text("ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
	CHECK(mesh_read_file(&m, p, 0, NULL, &e) == DRAPE_OK);
	p = put_text("bad.obj",
	             "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
	CHECK(mesh_read_file(&m, p, 1, NULL, &e) == DRAPE_E_INPUT);
	CHECK(m.vertex_count == 3 && m.triangle_count == 1);
	mesh_free(&m);
}

TEST(open_edges_of_closed_and_open_shapes)
{
	mesh m;
	drape_error e;
	/* a tetrahedron is closed */
	const char *p =
	    put_text("tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
	                        "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
	CHECK(read1(p, &m, &e) == DRAPE_OK);
	CHECK(mesh_find_open_edges(&m, &e) == DRAPE_OK);
	for (size_t t = 0; t < m.triangle_count; t++)
		CHECK(m.open_edges[t] == 0);
	mesh_free(&m);
	/* the same triangles as two objects: every edge is open */
	mesh_init(&m);
	p = put_text("t1.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
	CHECK(mesh_read_file(&m, p, 0, NULL, &e) == DRAPE_OK);
	p = put_text("t2.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 3 2\n");
	CHECK(mesh_read_file(&m, p, 1, NULL, &e) == DRAPE_OK);
	CHECK(mesh_find_open_edges(&m, &e) == DRAPE_OK);
	CHECK(m.open_edges[0] == 7 && m.open_edges[1] == 7);
	mesh_free(&m);
}

int main(void)
{
	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		return 1;
	}
	RUN(obj_quads_are_triangulated_and_negative_indices_work);
	RUN(obj_errors_name_file_and_line);
	RUN(degenerate_faces_are_skipped_and_counted);
	RUN(off_reads_polygons_and_reports_truncation);
	RUN(ply_ascii_and_both_binary_orders);
	RUN(stl_ascii_and_binary);
	RUN(file_level_errors);
	RUN(failed_file_leaves_mesh_as_before);
	RUN(open_edges_of_closed_and_open_shapes);
	if (harness_remove_dir(dir) != 0)
		printf("# could not remove %s\n", dir);
	return harness_done();
}
