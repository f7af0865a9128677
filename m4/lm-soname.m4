# LM_SONAME(MACRO, LIBS, NAME)
# -----------------------------
# The soname a program linked with LIBS records for libNAME (e.g.
# libcholmod.so.3), defined as MACRO in config.h for dlopen: the library
# opens it on first use instead of linking it. NAME may be a shell
# variable's value.
AC_DEFUN([LM_SONAME], [
AC_REQUIRE([AC_PROG_CC])
AC_REQUIRE([AC_PROG_AWK])
AC_CHECK_TOOL([OBJDUMP], [objdump], [false])
AC_CACHE_CHECK([the soname of lib$3], [lm_cv_$1], [
  lm_save_LIBS=$LIBS
  lm_save_LDFLAGS=$LDFLAGS
  LIBS="$2 $LIBS"
  LDFLAGS="$LDFLAGS -Wl,--no-as-needed"
  lm_cv_$1=
  AC_LINK_IFELSE([AC_LANG_PROGRAM([], [])],
    [lm_cv_$1=`$OBJDUMP -p conftest$EXEEXT 2>/dev/null |
      $AWK -v n="lib$3.so" '$[]1 == "NEEDED" && [index]($[]2, n) == 1 { print $[]2; exit }'`])
  LIBS=$lm_save_LIBS
  LDFLAGS=$lm_save_LDFLAGS
  AS_IF([test -z "$lm_cv_$1"], [lm_cv_$1=no])])
AS_IF([test "x$lm_cv_$1" = xno],
  [AC_MSG_ERROR([cannot tell the shared library (soname) that $2 links])])
AC_DEFINE_UNQUOTED([$1], ["$lm_cv_$1"], [a soname liblasmap opens on first use])
])
