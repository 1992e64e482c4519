# SPDX-License-Identifier: GPL-3.0-or-later
AC_PREREQ([2.69])
AC_INIT([drape], [0.1.0], [], [drape])
AC_CONFIG_SRCDIR([src/drape.h])
AC_CONFIG_AUX_DIR([build-aux])
AC_CONFIG_MACRO_DIR([m4])
AC_CONFIG_HEADERS([config.h])
AC_REQUIRE_AUX_FILE([tap-driver.sh])
AM_INIT_AUTOMAKE([foreign subdir-objects -Wall -Werror 1.16 color-tests])
AM_SILENT_RULES([yes])

# CGAL and OpenVDB make huge debug info; line tables are enough for
# stack traces and keep C++ builds fast.
: ${CFLAGS="-O2 -g"}
: ${CXXFLAGS="-O2 -g1"}
AC_PROG_CC
AC_PROG_CXX
AM_PROG_AR
LT_INIT([disable-static])
PKG_PROG_PKG_CONFIG

# --- warnings and sanitizers --------------------------------------------------
WARN_FLAGS="-Wall -Wextra -Wpedantic"
AC_ARG_ENABLE([werror],
  [AS_HELP_STRING([--enable-werror], [treat compiler warnings as errors (CI)])],
  [], [enable_werror=no])
AS_IF([test "x$enable_werror" = xyes], [WARN_FLAGS="$WARN_FLAGS -Werror"])
AC_SUBST([WARN_FLAGS])

# GCC's -O2 vectorises only loops that need no remainder; the hot
# `#pragma omp simd` scans (the inverse map's) have one.  The same code on
# every x86-64 machine, so the output stays the same everywhere.
VECTOR_FLAGS=
AC_MSG_CHECKING([whether $CC accepts -fvect-cost-model=dynamic])
save_CFLAGS=$CFLAGS
CFLAGS="$CFLAGS -fvect-cost-model=dynamic -Werror"
AC_COMPILE_IFELSE([AC_LANG_PROGRAM([], [])],
  [VECTOR_FLAGS=-fvect-cost-model=dynamic; AC_MSG_RESULT([yes])],
  [AC_MSG_RESULT([no])])
CFLAGS=$save_CFLAGS
AC_SUBST([VECTOR_FLAGS])

AC_ARG_ENABLE([sanitizers],
  [AS_HELP_STRING([--enable-sanitizers],
    [build with AddressSanitizer and UndefinedBehaviorSanitizer])],
  [], [enable_sanitizers=no])
SANITIZE_FLAGS=
AS_IF([test "x$enable_sanitizers" = xyes],
  [SANITIZE_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"])
AC_SUBST([SANITIZE_FLAGS])
# OpenVDB's readers load a file's flag bytes straight into bools: in the
# OpenVDB adapter alone, UBSan's bool check would report OpenVDB's headers
# on every forged file the fuzzer's corpus replays
VDB_SANITIZE_FLAGS=
AS_IF([test "x$enable_sanitizers" = xyes], [VDB_SANITIZE_FLAGS="-fno-sanitize=bool"])
AC_SUBST([VDB_SANITIZE_FLAGS])

# --- OpenMP (C and C++) -------------------------------------------------------
AC_LANG_PUSH([C])
AC_OPENMP
AC_LANG_POP([C])
AS_IF([test "x$ac_cv_prog_c_openmp" = xunsupported || test -z "$ac_cv_prog_c_openmp"],
  [AC_MSG_ERROR([the C compiler has no OpenMP support (Debian: gcc provides it via libgomp)])])
AC_LANG_PUSH([C++])
AC_OPENMP
AC_LANG_POP([C++])

# --- libm ---------------------------------------------------------------------
AC_SEARCH_LIBS([sqrt], [m])

# --- TBB ----------------------------------------------------------------------
AC_LANG_PUSH([C++])
AC_CHECK_HEADER([tbb/task_arena.h], [],
  [AC_MSG_ERROR([TBB headers not found: install libtbb-dev (scripts/setup does)])])
save_LIBS=$LIBS
LIBS="-ltbb $LIBS"
AC_MSG_CHECKING([for libtbb])
AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <tbb/task_arena.h>]],
  [[tbb::task_arena a(1); a.execute([]{});]])],
  [AC_MSG_RESULT([yes])],
  [AC_MSG_RESULT([no]); AC_MSG_ERROR([cannot link -ltbb: install libtbb-dev])])
LIBS=$save_LIBS

# --- OpenVDB: Debian ships no .pc file; header + link test -------------------
AC_CHECK_HEADER([openvdb/openvdb.h], [],
  [AC_MSG_ERROR([OpenVDB headers not found: install libopenvdb-dev (scripts/setup does)])])
OPENVDB_LIBS="-lopenvdb -ltbb -lImath-3_1"
save_LIBS=$LIBS
LIBS="$OPENVDB_LIBS $LIBS"
AC_MSG_CHECKING([whether OpenVDB links with $OPENVDB_LIBS])
AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <openvdb/openvdb.h>]],
  [[openvdb::initialize();]])],
  [AC_MSG_RESULT([yes])],
  [AC_MSG_RESULT([no])
   AC_MSG_ERROR([cannot link OpenVDB with $OPENVDB_LIBS: install libopenvdb-dev libtbb-dev libimath-dev])])
LIBS=$save_LIBS
AC_SUBST([OPENVDB_LIBS])

# --- CGAL (header-only) with GMP and MPFR -------------------------------------
AC_CHECK_HEADER([CGAL/AABB_tree.h], [],
  [AC_MSG_ERROR([CGAL headers not found: install libcgal-dev (scripts/setup does)])])
AC_CHECK_HEADER([gmp.h], [],
  [AC_MSG_ERROR([GMP headers not found: install libgmp-dev])])
AC_CHECK_HEADER([mpfr.h], [],
  [AC_MSG_ERROR([MPFR headers not found: install libmpfr-dev])])
AC_CHECK_LIB([gmp], [__gmpz_init], [],
  [AC_MSG_ERROR([cannot link -lgmp: install libgmp-dev])])
AC_CHECK_LIB([mpfr], [mpfr_init], [],
  [AC_MSG_ERROR([cannot link -lmpfr: install libmpfr-dev])])
CGAL_LIBS="-lmpfr -lgmp"
AC_SUBST([CGAL_LIBS])
AC_LANG_POP([C++])
# AC_CHECK_LIB prepends to LIBS; the libraries that need them say so.
LIBS=`echo "$LIBS" | sed -e 's/-lmpfr//g' -e 's/-lgmp//g'`

# --- OpenEXR, zstd and libpng -------------------------------------------------
PKG_CHECK_MODULES([OPENEXR], [OpenEXR >= 3], [],
  [AC_MSG_ERROR([OpenEXR not found: install libopenexr-dev (scripts/setup does)])])
PKG_CHECK_MODULES([ZSTD], [libzstd >= 1.4], [],
  [AC_MSG_ERROR([zstd not found: install libzstd-dev (scripts/setup does)])])
PKG_CHECK_MODULES([PNG], [libpng >= 1.6], [],
  [AC_MSG_ERROR([libpng not found: install libpng-dev (scripts/setup does)])])

# --- optional GL preview ------------------------------------------------------
AC_ARG_ENABLE([preview],
  [AS_HELP_STRING([--enable-preview],
    [build the drape-preview GL companion (default: when GLFW and libepoxy are found)])],
  [], [enable_preview=auto])
have_preview=no
AS_IF([test "x$enable_preview" != xno],
  [PKG_CHECK_MODULES([PREVIEW], [glfw3 epoxy], [have_preview=yes],
    [AS_IF([test "x$enable_preview" = xyes],
      [AC_MSG_ERROR([--enable-preview needs GLFW and libepoxy: install libglfw3-dev libepoxy-dev])])])])
AM_CONDITIONAL([BUILD_PREVIEW], [test "x$have_preview" = xyes])

AC_CONFIG_FILES([Makefile drape.pc])
AC_OUTPUT

AC_MSG_NOTICE([
  drape $PACKAGE_VERSION
  compiler flags:   $WARN_FLAGS $SANITIZE_FLAGS
  OpenMP:           $OPENMP_CFLAGS
  OpenVDB:          $OPENVDB_LIBS
  preview:          $have_preview
])
