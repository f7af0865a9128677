/* LasmapPointsItem: many dots in one item, one fill per paint. */
#include "config.h"

#include <math.h>

#include "lasmap-points-item.h"

struct _LasmapPointsItem {
	GooCanvasItemSimple parent_instance;
	GArray *xy; /* double pairs, canvas units, all finite */
	GooCanvasBounds box; /* of the points, canvas units; valid when xy->len */
	guint32 rgba;
	double dot_px;
};

G_DEFINE_TYPE(LasmapPointsItem, lasmap_points_item, GOO_TYPE_CANVAS_ITEM_SIMPLE)

static void lasmap_points_item_finalize(GObject *object)
{
	LasmapPointsItem *self = LASMAP_POINTS_ITEM(object);

	g_array_unref(self->xy);
	G_OBJECT_CLASS(lasmap_points_item_parent_class)->finalize(object);
}

/* One screen pixel in the item's units (the canvas is never rotated and
 * the item has no transform of its own). */
static double pixel_in_units(GooCanvasItemSimple *simple)
{
	double s = simple->canvas ? goo_canvas_get_scale(simple->canvas) : 1.0;

	return s > 0 ? 1.0 / s : 1.0;
}

static void lasmap_points_item_update(GooCanvasItemSimple *simple, cairo_t *cr)
{
	LasmapPointsItem *self = LASMAP_POINTS_ITEM(simple);
	double pad = self->dot_px * pixel_in_units(simple);

	(void)cr;

	if (self->xy->len == 0) {
		simple->bounds.x1 = simple->bounds.x2 = 0.0;
		simple->bounds.y1 = simple->bounds.y2 = 0.0;
		return;
	}
	simple->bounds.x1 = self->box.x1 - pad;
	simple->bounds.y1 = self->box.y1 - pad;
	simple->bounds.x2 = self->box.x2 + pad;
	simple->bounds.y2 = self->box.y2 + pad;
}

static void lasmap_points_item_paint(GooCanvasItemSimple *simple, cairo_t *cr,
				     const GooCanvasBounds *bounds)
{
	LasmapPointsItem *self = LASMAP_POINTS_ITEM(simple);
	const double *p = (const double *)(void *)self->xy->data;
	double size = self->dot_px * pixel_in_units(simple);
	double half = size / 2.0;
	double x1, y1, x2, y2;
	guint i, drawn = 0;

	(void)bounds;
	/* Only the dots inside the area being repainted (user units). */
	cairo_clip_extents(cr, &x1, &y1, &x2, &y2);
	x1 -= size, y1 -= size, x2 += size, y2 += size;
	cairo_new_path(cr);
	for (i = 0; i < self->xy->len / 2; i++) { /* len counts doubles */
		double x = p[2 * i], y = p[2 * i + 1];

		if (x < x1 || x > x2 || y < y1 || y > y2)
			continue;
		cairo_rectangle(cr, x - half, y - half, size, size);
		drawn++;
	}
	if (drawn == 0)
		return;
	cairo_set_source_rgba(cr, ((self->rgba >> 24) & 0xff) / 255.0,
			      ((self->rgba >> 16) & 0xff) / 255.0,
			      ((self->rgba >> 8) & 0xff) / 255.0,
			      (self->rgba & 0xff) / 255.0);
	cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
	cairo_fill(cr);
}

static gboolean lasmap_points_item_is_item_at(GooCanvasItemSimple *simple,
					      double x, double y, cairo_t *cr,
					      gboolean is_pointer_event)
{
	(void)simple, (void)x, (void)y, (void)cr, (void)is_pointer_event;
	return FALSE; /* dots are never picked: the canvas below pans */
}

static void lasmap_points_item_class_init(LasmapPointsItemClass *klass)
{
	GObjectClass *object_class = G_OBJECT_CLASS(klass);
	GooCanvasItemSimpleClass *simple_class = GOO_CANVAS_ITEM_SIMPLE_CLASS(klass);

	object_class->finalize = lasmap_points_item_finalize;
	simple_class->simple_update = lasmap_points_item_update;
	simple_class->simple_paint = lasmap_points_item_paint;
	simple_class->simple_is_item_at = lasmap_points_item_is_item_at;
}

static void lasmap_points_item_init(LasmapPointsItem *self)
{
	self->xy = g_array_new(FALSE, FALSE, sizeof(double));
	self->rgba = 0x000000ff;
	self->dot_px = 2.0;
}

GooCanvasItem *lasmap_points_item_new(GooCanvasItem *parent, guint32 rgba,
				      double dot_px)
{
	LasmapPointsItem *self = g_object_new(LASMAP_TYPE_POINTS_ITEM, NULL);

	self->rgba = rgba;
	self->dot_px = dot_px > 0 ? dot_px : 2.0;
	if (parent) {
		goo_canvas_item_add_child(parent, GOO_CANVAS_ITEM(self), -1);
		g_object_unref(self);
	}
	return GOO_CANVAS_ITEM(self);
}

static void add_points(LasmapPointsItem *self, const double *xy, size_t n)
{
	size_t i;

	for (i = 0; i < n; i++) {
		double x = xy[2 * i], y = xy[2 * i + 1];

		if (!isfinite(x) || !isfinite(y))
			continue;
		if (self->xy->len == 0) {
			self->box.x1 = self->box.x2 = x;
			self->box.y1 = self->box.y2 = y;
		} else {
			self->box.x1 = MIN(self->box.x1, x);
			self->box.x2 = MAX(self->box.x2, x);
			self->box.y1 = MIN(self->box.y1, y);
			self->box.y2 = MAX(self->box.y2, y);
		}
		g_array_append_val(self->xy, x);
		g_array_append_val(self->xy, y);
	}
	/* (len counts doubles; the pairs are len / 2.) */
}

void lasmap_points_item_set_points(LasmapPointsItem *self, const double *xy, size_t n)
{
	g_return_if_fail(LASMAP_IS_POINTS_ITEM(self));
	g_array_set_size(self->xy, 0);
	add_points(self, xy, n);
	goo_canvas_item_simple_changed(GOO_CANVAS_ITEM_SIMPLE(self), TRUE);
}

void lasmap_points_item_append_points(LasmapPointsItem *self, const double *xy, size_t n)
{
	g_return_if_fail(LASMAP_IS_POINTS_ITEM(self));
	add_points(self, xy, n);
	goo_canvas_item_simple_changed(GOO_CANVAS_ITEM_SIMPLE(self), TRUE);
}

size_t lasmap_points_item_get_count(LasmapPointsItem *self)
{
	g_return_val_if_fail(LASMAP_IS_POINTS_ITEM(self), 0);
	return self->xy->len / 2;
}

void lasmap_points_item_set_colour(LasmapPointsItem *self, guint32 rgba)
{
	g_return_if_fail(LASMAP_IS_POINTS_ITEM(self));
	if (self->rgba == rgba)
		return;
	self->rgba = rgba;
	goo_canvas_item_simple_changed(GOO_CANVAS_ITEM_SIMPLE(self), FALSE);
}

guint32 lasmap_points_item_get_colour(LasmapPointsItem *self)
{
	g_return_val_if_fail(LASMAP_IS_POINTS_ITEM(self), 0);
	return self->rgba;
}
