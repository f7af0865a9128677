/* LasmapCachedGroup: see lasmap-cached-group.h. */
#include "config.h"

#include <math.h>

#include "lasmap-cached-group.h"

/* Largest image side (pixels); beyond it the group paints directly. */
#define MAX_SIDE 4096

struct _LasmapCachedGroup {
	GooCanvasGroup parent_instance;
	cairo_surface_t *image;
	GooCanvasBounds area; /* canvas units the image covers */
	double scale;
	guint builds;
	gboolean disabled;
};

static GooCanvasItemIface *parent_iface;

static void item_iface_init(GooCanvasItemIface *iface);

G_DEFINE_TYPE_WITH_CODE(LasmapCachedGroup, lasmap_cached_group, GOO_TYPE_CANVAS_GROUP,
			G_IMPLEMENT_INTERFACE(GOO_TYPE_CANVAS_ITEM, item_iface_init))

void lasmap_cached_group_invalidate(LasmapCachedGroup *self)
{
	g_return_if_fail(LASMAP_IS_CACHED_GROUP(self));
	g_clear_pointer(&self->image, cairo_surface_destroy);
}

void lasmap_cached_group_set_enabled(LasmapCachedGroup *self, gboolean enabled)
{
	g_return_if_fail(LASMAP_IS_CACHED_GROUP(self));
	self->disabled = !enabled;
	lasmap_cached_group_invalidate(self);
}

guint lasmap_cached_group_get_builds(LasmapCachedGroup *self)
{
	g_return_val_if_fail(LASMAP_IS_CACHED_GROUP(self), 0);
	return self->builds;
}

static gboolean covers(const GooCanvasBounds *a, const GooCanvasBounds *b)
{
	return a->x1 <= b->x1 && a->y1 <= b->y1 && a->x2 >= b->x2 && a->y2 >= b->y2;
}

/* The visible part of the canvas with half a view of margin each way,
 * within the canvas's bounds, aligned on its pixel grid. */
static gboolean wanted_area(LasmapCachedGroup *self, GooCanvas *canvas, double scale,
			    const GooCanvasBounds *expose, GooCanvasBounds *out)
{
	GtkAdjustment *ha = gtk_scrollable_get_hadjustment(GTK_SCROLLABLE(canvas));
	GtkAdjustment *va = gtk_scrollable_get_vadjustment(GTK_SCROLLABLE(canvas));
	double cx1, cy1, cx2, cy2, x = 0, y = 0, w, h;

	(void)self;
	goo_canvas_get_bounds(canvas, &cx1, &cy1, &cx2, &cy2);
	if (ha && va) {
		x = gtk_adjustment_get_value(ha), y = gtk_adjustment_get_value(va);
		w = gtk_adjustment_get_page_size(ha) / scale;
		h = gtk_adjustment_get_page_size(va) / scale;
		goo_canvas_convert_from_pixels(canvas, &x, &y);
	} else {
		x = cx1, y = cy1, w = cx2 - cx1, h = cy2 - cy1;
	}
	out->x1 = MAX(cx1, MIN(x - w / 2, expose->x1));
	out->y1 = MAX(cy1, MIN(y - h / 2, expose->y1));
	out->x2 = MIN(cx2, MAX(x + 1.5 * w, expose->x2));
	out->y2 = MIN(cy2, MAX(y + 1.5 * h, expose->y2));
	/* Whole pixels from the canvas's corner, as the window's. */
	out->x1 = cx1 + floor((out->x1 - cx1) * scale) / scale;
	out->y1 = cy1 + floor((out->y1 - cy1) * scale) / scale;
	out->x2 = cx1 + ceil((out->x2 - cx1) * scale) / scale;
	out->y2 = cy1 + ceil((out->y2 - cy1) * scale) / scale;
	return out->x2 > out->x1 && out->y2 > out->y1 &&
	       (out->x2 - out->x1) * scale <= MAX_SIDE && (out->y2 - out->y1) * scale <= MAX_SIDE;
}

static void build(LasmapCachedGroup *self, const GooCanvasBounds *area, double scale)
{
	int w = (int)ceil((area->x2 - area->x1) * scale - 1e-6);
	int h = (int)ceil((area->y2 - area->y1) * scale - 1e-6);
	cairo_t *cr;

	g_clear_pointer(&self->image, cairo_surface_destroy);
	self->image = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, MAX(w, 1), MAX(h, 1));
	cr = cairo_create(self->image);
	cairo_scale(cr, scale, scale);
	cairo_translate(cr, -area->x1, -area->y1);
	parent_iface->paint(GOO_CANVAS_ITEM(self), cr, area, scale);
	cairo_destroy(cr);
	self->area = *area;
	self->scale = scale;
	self->builds++;
}

static void cached_paint(GooCanvasItem *item, cairo_t *cr, const GooCanvasBounds *bounds,
			 double scale)
{
	LasmapCachedGroup *self = LASMAP_CACHED_GROUP(item);
	GooCanvas *canvas = goo_canvas_item_get_canvas(item);
	GooCanvasBounds area;

	if (self->disabled || !canvas || goo_canvas_item_get_n_children(item) == 0) {
		parent_iface->paint(item, cr, bounds, scale);
		return;
	}
	if (!self->image || self->scale != scale || !covers(&self->area, bounds)) {
		if (!wanted_area(self, canvas, scale, bounds, &area) || !covers(&area, bounds)) {
			/* (A view too large to cache: paint as a plain group.) */
			lasmap_cached_group_invalidate(self);
			parent_iface->paint(item, cr, bounds, scale);
			return;
		}
		build(self, &area, scale);
	}
	cairo_save(cr);
	cairo_rectangle(cr, bounds->x1, bounds->y1, bounds->x2 - bounds->x1,
			bounds->y2 - bounds->y1);
	cairo_clip(cr);
	cairo_translate(cr, self->area.x1, self->area.y1);
	cairo_scale(cr, 1.0 / scale, 1.0 / scale);
	cairo_set_source_surface(cr, self->image, 0, 0);
	cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
	cairo_paint(cr);
	cairo_restore(cr);
}

static void item_iface_init(GooCanvasItemIface *iface)
{
	parent_iface = g_type_interface_peek_parent(iface);
	iface->paint = cached_paint;
}

static void lasmap_cached_group_finalize(GObject *object)
{
	lasmap_cached_group_invalidate(LASMAP_CACHED_GROUP(object));
	G_OBJECT_CLASS(lasmap_cached_group_parent_class)->finalize(object);
}

static void lasmap_cached_group_class_init(LasmapCachedGroupClass *klass)
{
	G_OBJECT_CLASS(klass)->finalize = lasmap_cached_group_finalize;
}

static void lasmap_cached_group_init(LasmapCachedGroup *self)
{
	(void)self;
}

GooCanvasItem *lasmap_cached_group_new(GooCanvasItem *parent)
{
	GooCanvasItem *item = g_object_new(LASMAP_TYPE_CACHED_GROUP, NULL);

	if (parent) {
		goo_canvas_item_add_child(parent, item, -1);
		g_object_unref(item);
	}
	return item;
}
