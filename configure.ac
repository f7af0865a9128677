dnl LasMap: laser-scan mapping and localization for a SICK LMS robot.
AC_PREREQ([2.69])
AC_INIT([LasMap], [0.1.0], [lasmap@example.org], [lasmap])
AC_CONFIG_SRCDIR([lib/liblasmap/scan/scan.c])
AC_CONFIG_AUX_DIR([build-aux])
AC_CONFIG_MACRO_DIR([m4])
AC_CONFIG_HEADERS([config.h])
AM_INIT_AUTOMAKE([1.16 foreign subdir-objects -Wall -Werror tar-ustar])
AM_SILENT_RULES([yes])

AC_PROG_CC
AC_USE_SYSTEM_EXTENSIONS
AS_IF([test "x$ac_cv_prog_cc_c11" = xno],
      [AC_MSG_ERROR([a C11 compiler is required])])
AC_PROG_CXX
AM_PROG_AR
LT_INIT([disable-static])
PKG_PROG_PKG_CONFIG

dnl Library versioning (libtool current:revision:age).
AC_SUBST([LASMAP_LT_VERSION], [0:0:0])

dnl ---------------------------------------------------------------- deps
AC_SEARCH_LIBS([cos], [m])
AC_CHECK_HEADER([pthread.h], [], [AC_MSG_ERROR([pthreads are required])])
PTHREAD_CFLAGS="-pthread"
PTHREAD_LIBS="-pthread"
AC_SUBST([PTHREAD_CFLAGS])
AC_SUBST([PTHREAD_LIBS])

dnl PCA: CBLAS and LAPACKE, opened on first use (base/lazy-blas.c): the
dnl headers to build, the sonames to open; OpenBLAS's thread control is
dnl looked up when BLAS is opened.
PKG_CHECK_MODULES([BLAS], [openblas], [lm_blas=openblas],
  [PKG_CHECK_MODULES([BLAS], [cblas], [lm_blas=cblas],
    [AC_MSG_ERROR([CBLAS not found: install libopenblas-dev])])])
PKG_CHECK_MODULES([LAPACKE], [lapacke], [],
  [AC_MSG_ERROR([LAPACKE not found: install liblapacke-dev])])
LM_SONAME([LM_BLAS_SONAME], [$BLAS_LIBS], [$lm_blas])
LM_SONAME([LM_LAPACKE_SONAME], [$LAPACKE_LIBS], [lapacke])

PKG_CHECK_MODULES([ZLIB], [zlib], [],
  [AC_MSG_ERROR([zlib not found: install zlib1g-dev])])

dnl drivers/dk40: SMBus transfers on Linux i2c-dev through libi2c.
AC_CHECK_HEADER([i2c/smbus.h], [],
  [AC_MSG_ERROR([i2c/smbus.h not found: install libi2c-dev])],
  [#include <linux/types.h>])
AC_CHECK_LIB([i2c], [i2c_smbus_read_byte_data], [I2C_LIBS=-li2c],
  [AC_MSG_ERROR([libi2c not found: install libi2c-dev])])
AC_SUBST([I2C_LIBS])
dnl Map export: ROS YAML with libyaml; Ghostscript is opened at run time
dnl (dlopen), so only its header is needed to build.
dnl Pose graphs: CHOLMOD's sparse Cholesky (SuiteSparse; no pkg-config
dnl file), opened on first use like BLAS (mapping/lazy-cholmod.c).
AC_CHECK_HEADER([suitesparse/cholmod.h], [],
  [AC_MSG_ERROR([CHOLMOD not found: install libsuitesparse-dev])])
AC_CHECK_LIB([cholmod], [cholmod_start], [CHOLMOD_LIBS=-lcholmod],
  [AC_MSG_ERROR([CHOLMOD not found: install libsuitesparse-dev])])
LM_SONAME([LM_CHOLMOD_SONAME], [$CHOLMOD_LIBS], [cholmod])
PKG_CHECK_MODULES([YAML], [yaml-0.1], [],
  [AC_MSG_ERROR([libyaml not found: install libyaml-dev])])
AC_CHECK_HEADER([ghostscript/iapi.h], [],
  [AC_MSG_ERROR([ghostscript/iapi.h not found: install libgs-dev])])
save_LIBS=$LIBS
AC_SEARCH_LIBS([dlopen], [dl], [], [AC_MSG_ERROR([dlopen is required])])
AS_IF([test "x$ac_cv_search_dlopen" != "xnone required"],
      [DL_LIBS=$ac_cv_search_dlopen])
LIBS=$save_LIBS
AC_SUBST([DL_LIBS])
dnl Whether CHOLMOD's LAPACK/BLAS is our BLAS (Debian: libblas.so.3 is
dnl OpenBLAS's): then BLAS is opened before it, which is cheaper.
AC_CACHE_CHECK([whether CHOLMOD brings $lm_cv_LM_BLAS_SONAME], [lm_cv_cholmod_blas], [
  save_LIBS=$LIBS
  LIBS="$CHOLMOD_LIBS $DL_LIBS $LIBS"
  AC_RUN_IFELSE([AC_LANG_PROGRAM([[#include <dlfcn.h>
#include <suitesparse/cholmod.h>]],
      [[cholmod_common c; cholmod_start(&c);
        return !dlopen(LM_BLAS_SONAME, RTLD_LAZY | RTLD_NOLOAD);]])],
    [lm_cv_cholmod_blas=yes], [lm_cv_cholmod_blas=no], [lm_cv_cholmod_blas=no])
  LIBS=$save_LIBS])
AS_IF([test "x$lm_cv_cholmod_blas" = xyes],
  [AC_DEFINE([LM_CHOLMOD_LOADS_BLAS], [1], [CHOLMOD's chain loads LM_BLAS_SONAME])])

dnl Robot protocol (lasmapd, lasmap/client.h): the schema is compiled with
dnl protoc-c at build time and the codec links libprotobuf-c.
PKG_CHECK_MODULES([PROTOBUF_C], [libprotobuf-c >= 1.4], [],
  [AC_MSG_ERROR([libprotobuf-c not found: install libprotobuf-c-dev])])
AC_PATH_PROG([PROTOC_C], [protoc-c], [no])
AS_IF([test "x$PROTOC_C" = xno],
      [AC_MSG_ERROR([protoc-c not found: install protobuf-c-compiler])])

PKG_CHECK_MODULES([CHECK], [check >= 0.11], [have_check=yes],
  [have_check=no; AC_MSG_WARN([Check not found: make check will fail (install the check package)])])
AM_CONDITIONAL([HAVE_CHECK], [test "x$have_check" = xyes])

dnl ---------------------------------------------------------------- GUI
dnl The desktop application `lasmap` (ui/): GTK 3 + GooCanvas 2; built when
dnl they are found unless --disable-gui; --enable-gui makes them required.
AC_ARG_ENABLE([gui],
  [AS_HELP_STRING([--disable-gui], [do not build the GTK desktop application])],
  [], [enable_gui=auto])
build_gui=no
AS_IF([test "x$enable_gui" != xno], [
  PKG_CHECK_MODULES([GUI], [gtk+-3.0 >= 3.22 goocanvas-2.0 >= 2.0 gio-2.0 >= 2.56],
    [build_gui=yes],
    [AS_IF([test "x$enable_gui" = xyes],
       [AC_MSG_ERROR([GTK 3 or GooCanvas 2 not found: install libgtk-3-dev libgoocanvas-2.0-dev])],
       [AC_MSG_WARN([GTK 3 or GooCanvas 2 not found: the desktop application is not built])])])
])
AS_IF([test "x$build_gui" = xyes], [
  AC_PATH_PROG([GLIB_COMPILE_RESOURCES], [glib-compile-resources])
  AC_PATH_PROG([GLIB_COMPILE_SCHEMAS], [glib-compile-schemas])
  AS_IF([test -z "$GLIB_COMPILE_RESOURCES" || test -z "$GLIB_COMPILE_SCHEMAS"],
    [AC_MSG_ERROR([glib-compile-resources or glib-compile-schemas not found: install libglib2.0-dev-bin])])
])
dnl Checks of the installed metadata, run when the validators are there.
AC_PATH_PROG([APPSTREAMCLI], [appstreamcli])
AC_PATH_PROG([DESKTOP_FILE_VALIDATE], [desktop-file-validate])
AM_CONDITIONAL([BUILD_GUI], [test "x$build_gui" = xyes])

dnl ---------------------------------------------------------------- i18n
AM_GNU_GETTEXT_VERSION([0.21])
AM_GNU_GETTEXT([external])
GETTEXT_PACKAGE=AC_PACKAGE_TARNAME
AC_SUBST([GETTEXT_PACKAGE])
AC_DEFINE_UNQUOTED([GETTEXT_PACKAGE], ["$GETTEXT_PACKAGE"], [gettext domain])

dnl ---------------------------------------------------------------- flags
WARN_CFLAGS="-Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wpointer-arith -Wformat=2"
AC_SUBST([WARN_CFLAGS])

AC_ARG_ENABLE([sanitizers],
  [AS_HELP_STRING([--enable-sanitizers],
    [build everything with AddressSanitizer and UndefinedBehaviorSanitizer])],
  [], [enable_sanitizers=no])
AS_IF([test "x$enable_sanitizers" = xyes], [
  SAN_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
  CFLAGS="$CFLAGS $SAN_FLAGS"
  CXXFLAGS="$CXXFLAGS $SAN_FLAGS"
  LDFLAGS="$LDFLAGS $SAN_FLAGS"
])
AM_CONDITIONAL([SANITIZERS], [test "x$enable_sanitizers" = xyes])

AC_CONFIG_FILES([
  Makefile
  po/Makefile.in
  lib/liblasmap/lasmap.pc
])
AC_OUTPUT

AC_MSG_RESULT([
  $PACKAGE_NAME $PACKAGE_VERSION
  compiler:     $CC $CFLAGS
  sanitizers:   $enable_sanitizers
  check:        $have_check
  nls:          $USE_NLS
  gui:          $build_gui
])
