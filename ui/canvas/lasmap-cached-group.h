/* LasmapCachedGroup: a GooCanvas group that paints its children once into
 * an image of the visible area (with a margin) at the current zoom, then
 * repaints from that image. The map's layers change seldom while the live
 * scan over them changes 75 times a second: with the cache, redrawing the
 * live scan's area no longer repaints every map point under it. The owner
 * calls lasmap_cached_group_invalidate() whenever a child changes; a new
 * zoom or a view scrolled out of the image rebuilds it by itself. */
#ifndef LASMAP_CACHED_GROUP_H
#define LASMAP_CACHED_GROUP_H

#include "lasmap-goo.h"

G_BEGIN_DECLS

G_DEFINE_AUTOPTR_CLEANUP_FUNC(GooCanvasGroup, g_object_unref)

#define LASMAP_TYPE_CACHED_GROUP (lasmap_cached_group_get_type())
G_DECLARE_FINAL_TYPE(LasmapCachedGroup, lasmap_cached_group, LASMAP, CACHED_GROUP,
		     GooCanvasGroup)

GooCanvasItem *lasmap_cached_group_new(GooCanvasItem *parent);
void lasmap_cached_group_invalidate(LasmapCachedGroup *self);
/* FALSE: paint as a plain group (the benchmark's baseline). */
void lasmap_cached_group_set_enabled(LasmapCachedGroup *self, gboolean enabled);
/* Times the image was built (for tests and the benchmark). */
guint lasmap_cached_group_get_builds(LasmapCachedGroup *self);

G_END_DECLS

#endif
