# SPDX-License-Identifier: GPL-3.0-or-later
ACLOCAL_AMFLAGS = -I m4

AM_CPPFLAGS = -I$(top_srcdir)/src -I$(top_srcdir)/vdb -D_FILE_OFFSET_BITS=64 -D_POSIX_C_SOURCE=200809L
# calls inside the library need not go through the PLT
AM_CFLAGS = -std=c11 -fno-semantic-interposition $(VECTOR_FLAGS) $(WARN_FLAGS) $(SANITIZE_FLAGS) $(OPENMP_CFLAGS)
AM_CXXFLAGS = -std=c++17 $(WARN_FLAGS) $(SANITIZE_FLAGS) $(OPENMP_CXXFLAGS)
AM_LDFLAGS = $(SANITIZE_FLAGS)

# ---- libdrape ----------------------------------------------------------------
lib_LTLIBRARIES = libdrape.la
include_HEADERS = src/drape.h
pkgconfigdir = $(libdir)/pkgconfig
pkgconfig_DATA = drape.pc

# The library is built as a convenience library of hidden symbols, so
# that libdrape.so exports only what drape.h declares (DRAPE_API); the
# unit tests link the convenience library itself, to reach the internals.
libdrape_la_SOURCES =
libdrapecore_la_SOURCES = \
	src/drape.h src/error_internal.h src/hash.h \
	src/error.c src/version.c src/memory_budget.h src/memory_budget.c \
	src/atomic_file.h src/atomic_file.c \
	src/mesh.h src/mesh.c src/text_cursor.c src/mesh_read.c src/mesh_obj.c src/mesh_off.c \
	src/mesh_ply.c src/mesh_stl.c src/mesh_topology.c src/mesh_files.c \
	src/grid.h src/grid.c src/grid_pack.c src/grid_file.c \
	src/point_hash.h src/point_hash.c \
	src/sample.h src/sample.c \
	src/bake_internal.h src/bake_data.c src/bake.c \
	src/scan.h src/scan.c src/scan_grid.c src/scan_bricks.h src/scan_bricks.c src/scan_thin.h src/scan_thin.c src/bake_scan.c src/bake_tessellate.c \
	src/edit_internal.h src/edit.c src/edit_objects.c src/edit_carry.c src/edit_parse.c src/edit_grammar.c src/edit_write.c \
	src/knn.h src/knn.c src/rotation.h src/vec3.h \
	src/solver_internal.h src/solver_build.c \
	src/solve_internal.h src/solve_setup.c src/solve.c src/solve_coarse.c src/solve_flow.c \
	src/solve_report.c \
	src/solution.c src/solution_file.c src/vdb_seal.h src/vdb_seal.c \
	src/map_internal.h src/map.c src/map_blend.c src/map_eval.c src/map_fit.c src/map_area.c src/map_table.c \
	src/viz.c src/png_write.c src/mesh_pov.c
libdrapecore_la_CPPFLAGS = $(AM_CPPFLAGS) $(PNG_CFLAGS) $(ZSTD_CFLAGS)
libdrapecore_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden
libdrapecore_la_LIBADD = libdrapevdb.la $(PNG_LIBS) $(ZSTD_LIBS)
libdrape_la_LIBADD = libdrapecore.la
libdrape_la_LDFLAGS = -version-info 0:0:0 -export-symbols-regex '^drape_' $(OPENMP_CFLAGS) $(SANITIZE_FLAGS)

# The only code that sees OpenVDB or CGAL; heavy headers, so few files.
noinst_LTLIBRARIES = libdrapecore.la libdrapevdb.la
libdrapevdb_la_SOURCES = vdb/drape_vdb.h vdb/closest_grid.cpp vdb/vdb_file.cpp
# OpenVDB's header asserts are its developers' checks (a forged bake tripped
# PointDataLeafNode's, aborting the reader); Drape checks what it reads
# itself, and a failed read is an error, so they are compiled out here
libdrapevdb_la_CPPFLAGS = $(AM_CPPFLAGS) -DNDEBUG
libdrapevdb_la_CXXFLAGS = $(AM_CXXFLAGS) $(VDB_SANITIZE_FLAGS)
libdrapevdb_la_LIBADD = $(OPENVDB_LIBS) $(CGAL_LIBS)

# ---- the drape command -------------------------------------------------------
bin_PROGRAMS = drape
drape_SOURCES = src/cli/cli.h src/cli/main.c src/cli/commands.c \
	src/cli/util.c src/cli/progress_bar.c src/cli/output_guard.c \
	src/cli/cmd_bake.c src/cli/cli_scene.h src/cli/cmd_bake_scene.c \
	src/cli/cmd_info.c src/cli/cmd_export.c src/cli/cmd_solve.c \
	src/cli/cmd_remap.c src/cli/cmd_viz.c src/cli/cmd_mesh2pov.c \
	src/cli/run_capture.c src/cli/cmd_farm.c src/cli/farm_shot.h \
	src/cli/farm_shot.c src/cli/farm_script.h src/cli/farm_script.c \
	src/cli/farm_scheduler.h src/cli/farm_slurm.c
drape_LDADD = libdrape.la -lm

# the GL companion (optional: GLFW and libepoxy)
if BUILD_PREVIEW
bin_PROGRAMS += drape-preview
endif
drape_preview_SOURCES = src/preview/preview.c src/preview/editor.h src/preview/editor.c \
	src/preview/render.h src/preview/render.c src/preview/screen_map.h src/preview/screen_map.c \
	src/preview/camera.h src/preview/camera.c src/preview/hud.h src/preview/hud.c \
	src/preview/gpu_map.h src/preview/gpu_map.c src/preview/shader.h src/preview/shader.c
drape_preview_CPPFLAGS = $(AM_CPPFLAGS) $(PREVIEW_CFLAGS)
drape_preview_LDADD = libdrape.la $(PREVIEW_LIBS) -lm

dist_man_MANS = doc/drape.1
if BUILD_PREVIEW
man_MANS = doc/drape-preview.1
endif

# ---- drape-povray.so: the plug-in povray-drape loads -----------------------
pkglib_LTLIBRARIES = drape-povray.la
drape_povray_la_SOURCES = plugin/drape_povray.h plugin/drape_povray.c \
	plugin/ray_turn.h plugin/ray_turn.c plugin/scene_bake.h plugin/scene_bake.c \
	plugin/solve_cache.h plugin/solve_cache.c
drape_povray_la_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/plugin
drape_povray_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden
drape_povray_la_LIBADD = libdrape.la -lm
drape_povray_la_LDFLAGS = -module -avoid-version -shared $(SANITIZE_FLAGS)

# ---- tests -------------------------------------------------------------------
LOG_DRIVER = env AM_TAP_AWK='$(AWK)' $(SHELL) $(top_srcdir)/build-aux/tap-driver.sh
TEST_LOG_DRIVER = $(LOG_DRIVER)
SH_LOG_DRIVER = $(LOG_DRIVER)
TEST_EXTENSIONS = .sh
SH_LOG_COMPILER = $(SHELL)
AM_TESTS_ENVIRONMENT = \
	DRAPE='$(abs_top_builddir)/drape'; export DRAPE; \
	MKMESH='$(abs_top_builddir)/tests/mkmesh'; export MKMESH; \
	SLOW_RENAME='$(abs_top_builddir)/tests/.libs/libslowrename.so'; export SLOW_RENAME; \
	srcdir='$(srcdir)'; export srcdir; \
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1; export ASAN_OPTIONS; \
	LSAN_OPTIONS=suppressions='$(abs_top_srcdir)/tests/lsan.supp'; export LSAN_OPTIONS; \
	UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1; export UBSAN_OPTIONS; \
	DRAPE_BUILD='$(abs_top_builddir)'; export DRAPE_BUILD; \
	IMGTOOL='$(abs_top_builddir)/tests/imgtool'; export IMGTOOL; \
	GRID_CHECK='$(abs_top_builddir)/tests/grid_check'; export GRID_CHECK; \
	POVRAY_DRAPE='$(abs_top_builddir)/povray/povray-drape'; export POVRAY_DRAPE; \
	DRAPE_POVRAY_PLUGIN='$(abs_top_builddir)/.libs/drape-povray.so'; export DRAPE_POVRAY_PLUGIN; \
	DRAPE_PREVIEW='$(abs_top_builddir)/drape-preview'; export DRAPE_PREVIEW;

check_PROGRAMS = tests/mkmesh \
	tests/unit/test_error tests/unit/test_mesh tests/unit/test_grid \
	tests/unit/test_bake tests/unit/test_scan tests/unit/test_edit tests/unit/test_solve tests/unit/test_fidelity \
	tests/unit/test_map tests/unit/test_viz tests/unit/test_plugin \
	tests/imgtool tests/grid_check tests/vdb_forge tests/fuzz/replay_edits tests/fuzz/replay_mesh \
	tests/fuzz/replay_bake
tests_fuzz_replay_edits_SOURCES = tests/fuzz/replay.c tests/fuzz/fuzz_edits.c
tests_fuzz_replay_edits_LDADD = $(UNIT_LDADD)
tests_fuzz_replay_mesh_SOURCES = tests/fuzz/replay.c tests/fuzz/fuzz_mesh.c
tests_fuzz_replay_mesh_LDADD = $(UNIT_LDADD)
tests_fuzz_replay_bake_SOURCES = tests/fuzz/replay.c tests/fuzz/fuzz_bake.c tests/fuzz/fuzz_new.cpp
tests_fuzz_replay_bake_LDADD = $(UNIT_LDADD)
tests_vdb_forge_SOURCES = tests/vdb_forge.cpp src/vdb_seal.c src/error.c
tests_vdb_forge_LDADD = $(OPENVDB_LIBS)
tests_imgtool_SOURCES = tests/imgtool.c
tests_imgtool_CPPFLAGS = $(AM_CPPFLAGS) $(PNG_CFLAGS)
tests_imgtool_LDADD = $(PNG_LIBS) -lm
tests_grid_check_SOURCES = tests/grid_check.c
tests_grid_check_LDADD = libdrape.la -lm
tests_mkmesh_SOURCES = tests/mkmesh.c
# preloaded by test_outputs to hold a run inside its write window
check_LTLIBRARIES = tests/libslowrename.la
tests_libslowrename_la_SOURCES = tests/slow_rename.c
tests_libslowrename_la_LDFLAGS = -module -avoid-version -shared -rpath /nowhere
tests_libslowrename_la_LIBADD = -ldl
tests_mkmesh_LDADD = -lm
# the C++ adapter is linked statically here: its runtime is named
UNIT_LDADD = libdrapecore.la -lstdc++ -lm
tests_unit_test_error_SOURCES = tests/unit/harness.h tests/unit/test_error.c
tests_unit_test_error_LDADD = $(UNIT_LDADD)
tests_unit_test_mesh_SOURCES = tests/unit/harness.h tests/unit/test_mesh.c
tests_unit_test_mesh_LDADD = $(UNIT_LDADD)
tests_unit_test_grid_SOURCES = tests/unit/harness.h tests/unit/mesh_fixture.h tests/unit/test_grid.c
tests_unit_test_grid_LDADD = $(UNIT_LDADD)
tests_unit_test_bake_SOURCES = tests/unit/harness.h tests/unit/mesh_fixture.h tests/unit/test_bake.c
tests_unit_test_bake_LDADD = $(UNIT_LDADD)
tests_unit_test_scan_SOURCES = tests/unit/harness.h tests/unit/test_scan.c
tests_unit_test_scan_LDADD = $(UNIT_LDADD)
tests_unit_test_edit_SOURCES = tests/unit/harness.h tests/unit/test_edit.c
tests_unit_test_edit_LDADD = $(UNIT_LDADD)
tests_unit_test_solve_SOURCES = tests/unit/harness.h tests/unit/mesh_fixture.h tests/unit/solve_fixture.h tests/unit/test_solve.c
tests_unit_test_solve_LDADD = $(UNIT_LDADD)
tests_unit_test_fidelity_SOURCES = tests/unit/harness.h tests/unit/mesh_fixture.h tests/unit/solve_fixture.h tests/unit/test_fidelity.c
tests_unit_test_fidelity_LDADD = $(UNIT_LDADD)
tests_unit_test_map_SOURCES = tests/unit/harness.h tests/unit/mesh_fixture.h tests/unit/solve_fixture.h tests/unit/test_map.c
tests_unit_test_map_LDADD = $(UNIT_LDADD)
tests_unit_test_viz_SOURCES = tests/unit/harness.h tests/unit/mesh_fixture.h tests/unit/solve_fixture.h tests/unit/test_viz.c
tests_unit_test_viz_LDADD = $(UNIT_LDADD)
tests_unit_test_plugin_SOURCES = tests/unit/harness.h tests/unit/mesh_fixture.h tests/unit/test_plugin.c \
	plugin/drape_povray.c plugin/drape_povray.h plugin/ray_turn.c plugin/ray_turn.h \
	plugin/scene_bake.c plugin/scene_bake.h plugin/solve_cache.c plugin/solve_cache.h
tests_unit_test_plugin_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/plugin
tests_unit_test_plugin_LDADD = $(UNIT_LDADD)

TESTS = tests/unit/test_error tests/unit/test_mesh tests/unit/test_grid \
	tests/unit/test_bake tests/unit/test_scan tests/unit/test_edit tests/unit/test_solve tests/unit/test_fidelity \
	tests/unit/test_map tests/unit/test_viz tests/unit/test_plugin \
	tests/cli/test_cli.sh tests/cli/test_bake.sh tests/cli/test_solve.sh \
	tests/cli/test_map.sh tests/cli/test_mesh2pov.sh tests/cli/test_damaged.sh \
	tests/cli/test_outputs.sh tests/cli/test_farm.sh tests/test_library.sh tests/test_format.sh \
	tests/fuzz/test_replay.sh $(TSAN_TESTS) $(POVRAY_TESTS) $(PREVIEW_TESTS)
# ThreadSanitizer (its own clang build of the core beside this one's
# adapter); left out of the AddressSanitizer run, whose adapter it cannot
# link
TSAN_TESTS = tests/tsan/test_tsan.sh
# renders by povray-drape (skipped until `make povray` built it); the
# sanitizer run leaves them out: they test the same plug-in code that
# tests/unit/test_plugin covers there, in an uninstrumented renderer
# the GL companion under Xvfb (skipped when it is not built); left out of
# the sanitizer run too: Mesa's own allocations are not ours to check
PREVIEW_TESTS = tests/preview/test_preview.sh
POVRAY_TESTS = tests/povray/test_errors.sh tests/povray/test_scene_bake.sh tests/povray/test_examples.sh \
	tests/povray/test_components.sh tests/povray/test_objects.sh tests/povray/test_regression.sh tests/povray/test_motion.sh tests/povray/test_shot.sh \
	tests/farm/test_farm.sh

EXTRA_DIST = LICENSE README.md tests/tap.sh tests/lsan.supp doc/drape-preview.1 \
	tests/test_library.sh tests/test_format.sh tests/cli/test_damaged.sh tests/cli/test_outputs.sh src/preview/.clang-format tests/cli/test_cli.sh tests/cli/test_bake.sh tests/cli/test_solve.sh \
	tests/cli/test_map.sh tests/cli/test_mesh2pov.sh \
	tests/povray/lib.sh tests/povray/test_errors.sh tests/povray/test_scene_bake.sh \
	tests/povray/test_examples.sh tests/povray/test_components.sh \
	tests/povray/test_objects.sh tests/povray/test_regression.sh tests/povray/test_motion.sh tests/povray/test_shot.sh tests/povray/golden \
	tests/preview/test_preview.sh tests/farm/test_farm.sh tests/farm/cluster.sh tests/cli/test_farm.sh \
	doc/ARCHITECTURE.md doc/bake.md doc/edits.md doc/solve.md doc/map.md doc/povray.md doc/preview.md doc/images .clang-format \
	scripts/setup scripts/build scripts/test scripts/demo scripts/povray \
	scripts/example \
	.ci/run plugin/povray/patches plugin/povray/src plugin/povray/README.md examples \
	bench/render bench/preview bench/farm doc/farm.md \
	bench/bake bench/bake_bench.c bench/solve bench/solve_bench.c \
	bench/map bench/map_bench.c bench/grid bench/grid_bench.c \
	tests/fuzz/run tests/fuzz/fuzz_edits.c tests/fuzz/fuzz_mesh.c tests/fuzz/fuzz_bake.c tests/fuzz/ubsan.ignore tests/fuzz/replay.c tests/fuzz/test_replay.sh \
	tests/fuzz/corpus \
	tests/tsan/run tests/tsan/test_tsan.sh tests/tsan/tsan.supp

# ---- benchmarks (built on demand: make bench) --------------------------------
EXTRA_PROGRAMS = bench/bake_bench bench/solve_bench bench/map_bench \
	bench/grid_bench
bench_bake_bench_SOURCES = bench/bake_bench.c bench/mesh_to_volume.cpp
bench_bake_bench_LDADD = libdrape.la $(OPENVDB_LIBS) -lm
bench_solve_bench_SOURCES = bench/solve_bench.c
bench_solve_bench_LDADD = libdrape.la -lm
bench_map_bench_SOURCES = bench/map_bench.c
bench_map_bench_LDADD = libdrape.la -lm
bench_grid_bench_SOURCES = bench/grid_bench.c
bench_grid_bench_LDADD = libdrape.la -lm
bench: bench/bake_bench$(EXEEXT) bench/solve_bench$(EXEEXT) \
	bench/map_bench$(EXEEXT) bench/grid_bench$(EXEEXT)
.PHONY: bench

# ---- the suite again under AddressSanitizer + UBSan --------------------------
ASAN_BUILDDIR = $(abs_top_builddir)/asan
check-asan:
	@mkdir -p '$(ASAN_BUILDDIR)'
	@cd '$(ASAN_BUILDDIR)' && { test -f Makefile || \
	  '$(abs_top_srcdir)/configure' --enable-sanitizers $(ASAN_CONFIGURE_FLAGS) \
	    --disable-preview CFLAGS='-O1 -g' CXXFLAGS='-O1 -g1' >configure.log || \
	  { cat configure.log; exit 1; }; }
	@$(MAKE) -C '$(ASAN_BUILDDIR)' check POVRAY_TESTS= PREVIEW_TESTS= TSAN_TESTS=
.PHONY: check-asan

clean-local:
	rm -rf '$(ASAN_BUILDDIR)'

# ---- povray-drape: POV-Ray patched (built on demand: make povray) -----------
# Fetches Debian's povray source package and builds it with Drape's patches
# and POV-Ray-side files into povray/ (about 10 minutes from scratch;
# cached, and incremental after a change to Drape's files).
# The plug-in is linked beside it, where povray-drape looks first.
povray: drape-povray.la
	sh $(top_srcdir)/scripts/povray $(abs_top_builddir)
	ln -sf ../.libs/drape-povray.so povray/drape-povray.so
.PHONY: povray

# beside the stock povray, never over it; only when it was built
install-exec-local:
	if test -x povray/povray-drape; then \
	  $(MKDIR_P) '$(DESTDIR)$(bindir)' && \
	  $(INSTALL_PROGRAM) povray/povray-drape '$(DESTDIR)$(bindir)/povray-drape'; \
	fi
uninstall-local:
	rm -f '$(DESTDIR)$(bindir)/povray-drape'
