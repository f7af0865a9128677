/* LasmapPointsItem: a GooCanvas item that draws a set of points as dots
 * of a fixed size in pixels, whatever the zoom (one scan, a map layer).
 * The points are in canvas units; the item only draws, it owns a copy of
 * the coordinates and no model. Replacing the points redraws only the old
 * and the new bounds. */
#ifndef LASMAP_POINTS_ITEM_H
#define LASMAP_POINTS_ITEM_H

#include "lasmap-goo.h"

G_BEGIN_DECLS

#define LASMAP_TYPE_POINTS_ITEM (lasmap_points_item_get_type())
G_DECLARE_FINAL_TYPE(LasmapPointsItem, lasmap_points_item, LASMAP, POINTS_ITEM,
		     GooCanvasItemSimple)

/* A new item under @parent, empty, drawn in @rgba (0xRRGGBBAA) with dots
 * of @dot_px pixels. */
GooCanvasItem *lasmap_points_item_new(GooCanvasItem *parent, guint32 rgba,
				      double dot_px);

/* Replace the points by @n pairs (x0, y0, x1, y1, ...) in canvas units;
 * non-finite pairs are skipped. */
void lasmap_points_item_set_points(LasmapPointsItem *self, const double *xy,
				   size_t n);
/* Add @n points after the existing ones. */
void lasmap_points_item_append_points(LasmapPointsItem *self, const double *xy,
				      size_t n);
size_t lasmap_points_item_get_count(LasmapPointsItem *self);
void lasmap_points_item_set_colour(LasmapPointsItem *self, guint32 rgba);
guint32 lasmap_points_item_get_colour(LasmapPointsItem *self);

G_END_DECLS

#endif
