/* GooCanvas 2 with the g_autoptr cleanups it does not declare itself,
 * which G_DECLARE_FINAL_TYPE needs for the parent types. */
#ifndef LASMAP_GOO_H
#define LASMAP_GOO_H

#include <goocanvas.h>

G_DEFINE_AUTOPTR_CLEANUP_FUNC(GooCanvas, g_object_unref)
G_DEFINE_AUTOPTR_CLEANUP_FUNC(GooCanvasItemSimple, g_object_unref)

#endif
