/* LasmapCanvas: the drawing area; see lasmap-canvas.h for the API. */
#include "config.h"

#include <math.h>

#include "lasmap-canvas.h"
#include "lasmap-cached-group.h"
#include "lasmap-points-item.h"

/* Half-size of the canvas until the content needs more (m). */
#define INITIAL_HALF_M 40.0
#define MARGIN_M 10.0
#define SYMBOL_RADIUS_PX 5.0
#define SYMBOL_ARROW_PX 18.0
#define DOT_PX 2.0

struct _LasmapCanvas {
	GooCanvas parent_instance;

	double half_m; /* the canvas spans [-half_m, half_m] on both axes */
	gboolean grid_visible;
	int grid_spacing_m;
	gboolean live_visible;

	GooCanvasItem *grid;
	GooCanvasItem *axis_x, *axis_y, *label_x, *label_y;
	GooCanvasItem *layers;   /* LasmapCachedGroup of LasmapPointsItem */
	GooCanvasItem *trajectory;
	GooCanvasItem *markers;  /* group of symbol groups */
	GooCanvasItem *live;
	GooCanvasItem *robot;

	GHashTable *layer_by_id; /* char * -> LasmapPointsItem (borrowed) */
	GHashTable *marker_by_id; /* guint -> GooCanvasItem (borrowed) */
	guint next_marker;
	GArray *traj;            /* lm_pose */
	GArray *buf;             /* scratch: double pairs */

	gboolean dragging;
	double drag_x, drag_y;   /* root coordinates at the last motion */
};

G_DEFINE_TYPE(LasmapCanvas, lasmap_canvas, GOO_TYPE_CANVAS)

enum {
	PROP_0,
	PROP_ZOOM,
	PROP_GRID_VISIBLE,
	PROP_GRID_SPACING,
	PROP_LIVE_SCAN_VISIBLE,
	N_PROPS
};
static GParamSpec *props[N_PROPS];

enum { SIG_POINTER_MOVED, SIG_POINTER_LEFT, N_SIGNALS };
static guint signals[N_SIGNALS];

void lasmap_canvas_map_to_units(double x_m, double y_m, double *u, double *v)
{
	/* x forward is up the screen (-v), y left is -u. */
	*u = -100.0 * y_m;
	*v = -100.0 * x_m;
}

void lasmap_canvas_units_to_map(double u, double v, double *x_m, double *y_m)
{
	*x_m = -v / 100.0;
	*y_m = -u / 100.0;
}

static double scale_of(LasmapCanvas *self)
{
	return goo_canvas_get_scale(GOO_CANVAS(self));
}

/* ------------------------------------------------------------ background */

static void update_grid(LasmapCanvas *self)
{
	double s = scale_of(self);
	double half = self->half_m * 100.0;
	double step = self->grid_spacing_m * 100.0;
	/* The grid starts on a line through the origin. */
	double start = -floor(half / step) * step;

	g_object_set(self->grid, "x", start, "y", start,
		     "width", 2 * -start, "height", 2 * -start,
		     "x-step", step, "y-step", step,
		     "horz-grid-line-width", 1.0 / s,
		     "vert-grid-line-width", 1.0 / s,
		     "visibility", self->grid_visible ? GOO_CANVAS_ITEM_VISIBLE
						       : GOO_CANVAS_ITEM_HIDDEN,
		     NULL);
}

static void update_axes(LasmapCanvas *self)
{
	double s = scale_of(self);
	double half = self->half_m * 100.0;
	GooCanvasPoints *p = goo_canvas_points_new(2);

	/* x axis: vertical, y axis: horizontal, both through the origin. */
	p->coords[0] = 0, p->coords[1] = half, p->coords[2] = 0, p->coords[3] = -half;
	g_object_set(self->axis_x, "points", p, "line-width", 1.5 / s, NULL);
	p->coords[0] = half, p->coords[1] = 0, p->coords[2] = -half, p->coords[3] = 0;
	g_object_set(self->axis_y, "points", p, "line-width", 1.5 / s, NULL);
	goo_canvas_points_unref(p);
	goo_canvas_item_set_simple_transform(self->label_x, 4.0 / s, -4.0 / s, 1.0 / s, 0);
	goo_canvas_item_set_simple_transform(self->label_y, -4.0 / s, 4.0 / s, 1.0 / s, 0);
}

static void set_symbol_scale(GooCanvasItem *symbol, double s)
{
	double x, y, scale, rotation;

	goo_canvas_item_get_simple_transform(symbol, &x, &y, &scale, &rotation);
	goo_canvas_item_set_simple_transform(symbol, x, y, 1.0 / s, rotation);
}

/* Everything drawn at a fixed size on screen follows the zoom. */
static void update_for_scale(LasmapCanvas *self)
{
	double s = scale_of(self);
	int i, n;

	update_grid(self);
	update_axes(self);
	set_symbol_scale(self->robot, s);
	n = goo_canvas_item_get_n_children(self->markers);
	for (i = 0; i < n; i++)
		set_symbol_scale(goo_canvas_item_get_child(self->markers, i), s);
	g_object_set(self->trajectory, "line-width", 1.5 / s, NULL);
}

/* Grow the canvas so that a box (canvas units) fits with a margin. */
static void ensure_bounds(LasmapCanvas *self, double u1, double v1, double u2, double v2)
{
	double need = MAX(MAX(fabs(u1), fabs(u2)), MAX(fabs(v1), fabs(v2))) / 100.0;
	double half;

	if (!isfinite(need) || need + MARGIN_M / 2 <= self->half_m)
		return;
	half = ceil((need + MARGIN_M) / 10.0) * 10.0;
	self->half_m = half;
	goo_canvas_set_bounds(GOO_CANVAS(self), -half * 100, -half * 100, half * 100, half * 100);
	update_grid(self);
	update_axes(self);
}

/* ------------------------------------------------------------ symbols */

/* A dot with an arrow along its heading, pointing up in its own frame;
 * placed and turned with its simple transform, scaled to stay the same
 * size on screen. */
static GooCanvasItem *symbol_new(GooCanvasItem *parent, guint32 rgba, const char *label)
{
	GooCanvasItem *g = goo_canvas_group_new(parent, NULL);

	goo_canvas_ellipse_new(g, 0, 0, SYMBOL_RADIUS_PX, SYMBOL_RADIUS_PX,
			       "fill-color-rgba", rgba, "line-width", 0.0,
			       "stroke-color-rgba", 0, NULL);
	goo_canvas_polyline_new(g, FALSE, 2, 0.0, 0.0, 0.0, -SYMBOL_ARROW_PX,
				"stroke-color-rgba", rgba, "line-width", 2.0,
				"end-arrow", TRUE, "arrow-length", 4.0,
				"arrow-width", 4.0, NULL);
	if (label && *label)
		goo_canvas_text_new(g, label, SYMBOL_RADIUS_PX + 2, 0, -1, GOO_CANVAS_ANCHOR_W,
				    "fill-color-rgba", rgba, "font", "Sans 8", NULL);
	g_object_set(g, "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	return g;
}

static void symbol_place(LasmapCanvas *self, GooCanvasItem *symbol, const lm_pose *pose)
{
	double u, v;

	lasmap_canvas_map_to_units(pose->x, pose->y, &u, &v);
	/* Counter-clockwise in the map is counter-clockwise on the screen,
	 * i.e. a negative rotation in GooCanvas (y down). */
	goo_canvas_item_set_simple_transform(symbol, u, v, 1.0 / scale_of(self),
					     -pose->theta * 180.0 / G_PI);
}

static gboolean pose_finite(const lm_pose *p)
{
	return p && isfinite(p->x) && isfinite(p->y) && isfinite(p->theta);
}

/* ------------------------------------------------------------ points */

/* The current points of @scan placed by @pose, in canvas units, into
 * self->buf; returns the number of pairs. */
static size_t scan_to_units(LasmapCanvas *self, const lm_scan *scan, const lm_pose *pose)
{
	size_t i, n = scan ? lm_scan_size(scan) : 0, k = 0;
	double *d;

	g_array_set_size(self->buf, 2 * n);
	d = (double *)(void *)self->buf->data;
	for (i = 0; i < n; i++) {
		lm_point p;

		if (lm_scan_status(scan, i) != LM_RAY_VALID)
			continue;
		p = lm_scan_point(scan, i);
		if (pose)
			p = lm_pose_apply(pose, p);
		lasmap_canvas_map_to_units(p.x, p.y, &d[2 * k], &d[2 * k + 1]);
		k++;
	}
	return k;
}

static void grow_for_buf(LasmapCanvas *self, size_t n)
{
	const double *d = (const double *)(void *)self->buf->data;
	double u1 = 0, v1 = 0, u2 = 0, v2 = 0;
	size_t i;

	for (i = 0; i < n; i++) {
		u1 = MIN(u1, d[2 * i]), u2 = MAX(u2, d[2 * i]);
		v1 = MIN(v1, d[2 * i + 1]), v2 = MAX(v2, d[2 * i + 1]);
	}
	ensure_bounds(self, u1, v1, u2, v2);
}

/* Every change to a layer goes through here: the layers' image is
 * rebuilt at the next paint. */
static void layers_changed(LasmapCanvas *self)
{
	lasmap_cached_group_invalidate(LASMAP_CACHED_GROUP(self->layers));
}

void lasmap_canvas_set_layer_cache(LasmapCanvas *self, gboolean enabled)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	lasmap_cached_group_set_enabled(LASMAP_CACHED_GROUP(self->layers), enabled);
	gtk_widget_queue_draw(GTK_WIDGET(self));
}

static LasmapPointsItem *layer_get(LasmapCanvas *self, const char *id, guint32 rgba)
{
	LasmapPointsItem *item = g_hash_table_lookup(self->layer_by_id, id);

	if (!item) {
		layers_changed(self);
		item = LASMAP_POINTS_ITEM(lasmap_points_item_new(self->layers, rgba, DOT_PX));
		g_hash_table_insert(self->layer_by_id, g_strdup(id), item);
	} else {
		lasmap_points_item_set_colour(item, rgba);
	}
	return item;
}

void lasmap_canvas_set_live_scan(LasmapCanvas *self, const lm_scan *scan, const lm_pose *pose)
{
	size_t n;

	g_return_if_fail(LASMAP_IS_CANVAS(self));
	n = scan_to_units(self, scan, pose);
	lasmap_points_item_set_points(LASMAP_POINTS_ITEM(self->live),
				      (const double *)(void *)self->buf->data, n);
}

void lasmap_canvas_set_live_scan_visible(LasmapCanvas *self, gboolean visible)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	visible = !!visible;
	if (self->live_visible == visible)
		return;
	self->live_visible = visible;
	g_object_set(self->live, "visibility",
		     visible ? GOO_CANVAS_ITEM_VISIBLE : GOO_CANVAS_ITEM_HIDDEN, NULL);
	g_object_notify_by_pspec(G_OBJECT(self), props[PROP_LIVE_SCAN_VISIBLE]);
}

gboolean lasmap_canvas_get_live_scan_visible(LasmapCanvas *self)
{
	g_return_val_if_fail(LASMAP_IS_CANVAS(self), FALSE);
	return self->live_visible;
}

/* A scan's points in canvas units, in the layer @id (made if new):
 * replacing its points or appended to them. */
static void put_layer_scan(LasmapCanvas *self, const char *id, const lm_scan *scan,
			   const lm_pose *pose, guint32 rgba, gboolean append)
{
	LasmapPointsItem *layer;
	size_t n;

	n = scan_to_units(self, scan, pose);
	grow_for_buf(self, n);
	layers_changed(self);
	layer = layer_get(self, id, rgba);
	if (append)
		lasmap_points_item_append_points(layer, (const double *)(void *)self->buf->data, n);
	else
		lasmap_points_item_set_points(layer, (const double *)(void *)self->buf->data, n);
}

void lasmap_canvas_set_layer_scan(LasmapCanvas *self, const char *id, const lm_scan *scan,
				  const lm_pose *pose, guint32 rgba)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self) && id);
	put_layer_scan(self, id, scan, pose, rgba, FALSE);
}

void lasmap_canvas_append_layer_scan(LasmapCanvas *self, const char *id, const lm_scan *scan,
				     const lm_pose *pose, guint32 rgba)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self) && id);
	put_layer_scan(self, id, scan, pose, rgba, TRUE);
}

void lasmap_canvas_set_layer_points(LasmapCanvas *self, const char *id, const lm_point *points,
				    size_t n, guint32 rgba)
{
	double *d;
	size_t i;

	g_return_if_fail(LASMAP_IS_CANVAS(self) && id && (points || n == 0));
	g_array_set_size(self->buf, 2 * n);
	d = (double *)(void *)self->buf->data;
	for (i = 0; i < n; i++)
		lasmap_canvas_map_to_units(points[i].x, points[i].y, &d[2 * i], &d[2 * i + 1]);
	grow_for_buf(self, n);
	layers_changed(self);
	lasmap_points_item_set_points(layer_get(self, id, rgba), d, n);
}

void lasmap_canvas_set_layer_map(LasmapCanvas *self, const char *id, const lm_map *map,
				 guint32 rgba)
{
	LasmapPointsItem *item;
	size_t i, count;

	g_return_if_fail(LASMAP_IS_CANVAS(self) && id && map);
	layers_changed(self);
	item = layer_get(self, id, rgba);
	lasmap_points_item_set_points(item, NULL, 0);
	count = lm_map_count(map);
	for (i = 0; i < count; i++) {
		lm_pose pose = lm_map_pose(map, i);
		size_t n = scan_to_units(self, lm_map_scan(map, i), &pose);

		grow_for_buf(self, n);
		lasmap_points_item_append_points(item, (const double *)(void *)self->buf->data, n);
	}
}

void lasmap_canvas_set_layer_colour(LasmapCanvas *self, const char *id, guint32 rgba)
{
	LasmapPointsItem *item;

	g_return_if_fail(LASMAP_IS_CANVAS(self) && id);
	item = g_hash_table_lookup(self->layer_by_id, id);
	if (item) {
		layers_changed(self);
		lasmap_points_item_set_colour(item, rgba);
	}
}

void lasmap_canvas_set_layer_visible(LasmapCanvas *self, const char *id, gboolean visible)
{
	GooCanvasItem *item;

	g_return_if_fail(LASMAP_IS_CANVAS(self) && id);
	item = g_hash_table_lookup(self->layer_by_id, id);
	if (item) {
		layers_changed(self);
		g_object_set(item, "visibility",
			     visible ? GOO_CANVAS_ITEM_VISIBLE : GOO_CANVAS_ITEM_HIDDEN, NULL);
	}
}

void lasmap_canvas_raise_layer(LasmapCanvas *self, const char *id)
{
	GooCanvasItem *item;

	g_return_if_fail(LASMAP_IS_CANVAS(self) && id);
	item = g_hash_table_lookup(self->layer_by_id, id);
	if (item) {
		layers_changed(self);
		goo_canvas_item_raise(item, NULL);
	}
}

gboolean lasmap_canvas_has_layer(LasmapCanvas *self, const char *id)
{
	g_return_val_if_fail(LASMAP_IS_CANVAS(self) && id, FALSE);
	return g_hash_table_contains(self->layer_by_id, id);
}

size_t lasmap_canvas_get_layer_size(LasmapCanvas *self, const char *id)
{
	LasmapPointsItem *item;

	g_return_val_if_fail(LASMAP_IS_CANVAS(self) && id, 0);
	item = g_hash_table_lookup(self->layer_by_id, id);
	return item ? lasmap_points_item_get_count(item) : 0;
}

guint lasmap_canvas_get_layer_count(LasmapCanvas *self)
{
	g_return_val_if_fail(LASMAP_IS_CANVAS(self), 0);
	return g_hash_table_size(self->layer_by_id);
}

void lasmap_canvas_remove_layer(LasmapCanvas *self, const char *id)
{
	GooCanvasItem *item;

	g_return_if_fail(LASMAP_IS_CANVAS(self) && id);
	item = g_hash_table_lookup(self->layer_by_id, id);
	if (!item)
		return;
	layers_changed(self);
	g_hash_table_remove(self->layer_by_id, id);
	goo_canvas_item_remove(item);
}

void lasmap_canvas_clear_layers(LasmapCanvas *self)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	layers_changed(self);
	g_hash_table_remove_all(self->layer_by_id);
	while (goo_canvas_item_get_n_children(self->layers) > 0)
		goo_canvas_item_remove_child(self->layers, 0);
}

/* ------------------------------------------------------------ robot etc. */

void lasmap_canvas_set_robot_pose(LasmapCanvas *self, const lm_pose *pose)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	if (!pose_finite(pose)) {
		g_object_set(self->robot, "visibility", GOO_CANVAS_ITEM_HIDDEN, NULL);
		return;
	}
	symbol_place(self, self->robot, pose);
	g_object_set(self->robot, "visibility", GOO_CANVAS_ITEM_VISIBLE, NULL);
}

static void update_trajectory(LasmapCanvas *self)
{
	guint i, n = self->traj->len;
	GooCanvasPoints *p;
	double u1 = 0, v1 = 0, u2 = 0, v2 = 0;

	if (n < 2) {
		g_object_set(self->trajectory, "visibility", GOO_CANVAS_ITEM_HIDDEN, NULL);
		return;
	}
	p = goo_canvas_points_new((int)n);
	for (i = 0; i < n; i++) {
		const lm_pose *q = &g_array_index(self->traj, lm_pose, i);

		lasmap_canvas_map_to_units(q->x, q->y, &p->coords[2 * i], &p->coords[2 * i + 1]);
		u1 = MIN(u1, p->coords[2 * i]), u2 = MAX(u2, p->coords[2 * i]);
		v1 = MIN(v1, p->coords[2 * i + 1]), v2 = MAX(v2, p->coords[2 * i + 1]);
	}
	ensure_bounds(self, u1, v1, u2, v2);
	g_object_set(self->trajectory, "points", p, "visibility", GOO_CANVAS_ITEM_VISIBLE, NULL);
	goo_canvas_points_unref(p);
}

void lasmap_canvas_set_trajectory(LasmapCanvas *self, const lm_pose *poses, size_t n)
{
	size_t i;

	g_return_if_fail(LASMAP_IS_CANVAS(self) && (poses || n == 0));
	g_array_set_size(self->traj, 0);
	for (i = 0; i < n; i++)
		if (pose_finite(&poses[i]))
			g_array_append_val(self->traj, poses[i]);
	update_trajectory(self);
}

void lasmap_canvas_append_trajectory(LasmapCanvas *self, const lm_pose *pose)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	if (!pose_finite(pose))
		return;
	g_array_append_val(self->traj, *pose);
	update_trajectory(self);
}

guint lasmap_canvas_add_marker(LasmapCanvas *self, const lm_pose *pose, guint32 rgba,
			       const char *label)
{
	GooCanvasItem *m;
	guint id;

	g_return_val_if_fail(LASMAP_IS_CANVAS(self), 0);
	if (!pose_finite(pose))
		return 0;
	m = symbol_new(self->markers, rgba, label);
	symbol_place(self, m, pose);
	id = ++self->next_marker;
	g_hash_table_insert(self->marker_by_id, GUINT_TO_POINTER(id), m);
	return id;
}

void lasmap_canvas_remove_marker(LasmapCanvas *self, guint id)
{
	GooCanvasItem *m;

	g_return_if_fail(LASMAP_IS_CANVAS(self));
	m = g_hash_table_lookup(self->marker_by_id, GUINT_TO_POINTER(id));
	if (!m)
		return;
	g_hash_table_remove(self->marker_by_id, GUINT_TO_POINTER(id));
	goo_canvas_item_remove(m);
}

void lasmap_canvas_clear_markers(LasmapCanvas *self)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	g_hash_table_remove_all(self->marker_by_id);
	while (goo_canvas_item_get_n_children(self->markers) > 0)
		goo_canvas_item_remove_child(self->markers, 0);
}

/* ------------------------------------------------------------ view */

static void viewport_size(LasmapCanvas *self, double *w, double *h)
{
	GtkAllocation a;

	gtk_widget_get_allocation(GTK_WIDGET(self), &a);
	*w = MAX(a.width, 1);
	*h = MAX(a.height, 1);
}

/* Widget-relative pixels to canvas units. */
static void widget_to_units(LasmapCanvas *self, double *x, double *y)
{
	*x += gtk_adjustment_get_value(gtk_scrollable_get_hadjustment(GTK_SCROLLABLE(self)));
	*y += gtk_adjustment_get_value(gtk_scrollable_get_vadjustment(GTK_SCROLLABLE(self)));
	goo_canvas_convert_from_pixels(GOO_CANVAS(self), x, y);
}

/* Scroll so that canvas point (@u, @v) is at widget position (@wx, @wy). */
static void scroll_point_to(LasmapCanvas *self, double u, double v, double wx, double wy)
{
	double s = scale_of(self);

	goo_canvas_scroll_to(GOO_CANVAS(self), u - wx / s, v - wy / s);
}

static void set_zoom_at(LasmapCanvas *self, double percent, double wx, double wy)
{
	double u = wx, v = wy;

	percent = CLAMP(percent, LASMAP_CANVAS_ZOOM_MIN, LASMAP_CANVAS_ZOOM_MAX);
	if (fabs(percent / 100.0 - scale_of(self)) < 1e-9)
		return;
	widget_to_units(self, &u, &v);
	goo_canvas_set_scale(GOO_CANVAS(self), percent / 100.0);
	update_for_scale(self);
	scroll_point_to(self, u, v, wx, wy);
	g_object_notify_by_pspec(G_OBJECT(self), props[PROP_ZOOM]);
}

void lasmap_canvas_set_zoom(LasmapCanvas *self, double percent)
{
	double w, h;

	g_return_if_fail(LASMAP_IS_CANVAS(self));
	if (!isfinite(percent))
		return;
	viewport_size(self, &w, &h);
	set_zoom_at(self, percent, w / 2, h / 2);
}

double lasmap_canvas_get_zoom(LasmapCanvas *self)
{
	g_return_val_if_fail(LASMAP_IS_CANVAS(self), 100.0);
	return scale_of(self) * 100.0;
}

void lasmap_canvas_zoom_by(LasmapCanvas *self, double factor)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	lasmap_canvas_set_zoom(self, lasmap_canvas_get_zoom(self) * factor);
}

static gboolean item_box(GooCanvasItem *item, GooCanvasBounds *box)
{
	GooCanvasItemVisibility vis;

	g_object_get(item, "visibility", &vis, NULL);
	if (vis != GOO_CANVAS_ITEM_VISIBLE)
		return FALSE;
	goo_canvas_item_get_bounds(item, box);
	return box->x2 > box->x1 || box->y2 > box->y1;
}

void lasmap_canvas_zoom_to_fit(LasmapCanvas *self)
{
	GooCanvasItem *items[] = { self->layers, self->live, self->trajectory,
				   self->markers, self->robot };
	double x1 = G_MAXDOUBLE, y1 = G_MAXDOUBLE, x2 = -G_MAXDOUBLE, y2 = -G_MAXDOUBLE;
	double w, h, bw, bh, s, u, v;
	gboolean any = FALSE;
	size_t i;

	g_return_if_fail(LASMAP_IS_CANVAS(self));
	/* (Item bounds are in canvas units.) */
	for (i = 0; i < G_N_ELEMENTS(items); i++) {
		GooCanvasBounds b;

		if (!item_box(items[i], &b))
			continue;
		x1 = MIN(x1, b.x1), y1 = MIN(y1, b.y1);
		x2 = MAX(x2, b.x2), y2 = MAX(y2, b.y2);
		any = TRUE;
	}
	if (!any) { /* nothing drawn: 5 m around the origin */
		x1 = y1 = -500, x2 = y2 = 500;
	}
	viewport_size(self, &w, &h);
	bw = MAX(x2 - x1, 50.0), bh = MAX(y2 - y1, 50.0);
	s = 0.95 * MIN(w / bw, h / bh);
	u = (x1 + x2) / 2, v = (y1 + y2) / 2;
	s = CLAMP(s * 100.0, LASMAP_CANVAS_ZOOM_MIN, LASMAP_CANVAS_ZOOM_MAX) / 100.0;
	goo_canvas_set_scale(GOO_CANVAS(self), s);
	update_for_scale(self);
	scroll_point_to(self, u, v, w / 2, h / 2);
	g_object_notify_by_pspec(G_OBJECT(self), props[PROP_ZOOM]);
}

void lasmap_canvas_centre(LasmapCanvas *self)
{
	double w, h;

	g_return_if_fail(LASMAP_IS_CANVAS(self));
	viewport_size(self, &w, &h);
	scroll_point_to(self, 0, 0, w / 2, h / 2);
}

void lasmap_canvas_set_grid_visible(LasmapCanvas *self, gboolean visible)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	visible = !!visible;
	if (self->grid_visible == visible)
		return;
	self->grid_visible = visible;
	update_grid(self);
	g_object_notify_by_pspec(G_OBJECT(self), props[PROP_GRID_VISIBLE]);
}

gboolean lasmap_canvas_get_grid_visible(LasmapCanvas *self)
{
	g_return_val_if_fail(LASMAP_IS_CANVAS(self), FALSE);
	return self->grid_visible;
}

void lasmap_canvas_set_grid_spacing(LasmapCanvas *self, int metres)
{
	g_return_if_fail(LASMAP_IS_CANVAS(self));
	if (metres != 1 && metres != 2 && metres != 5 && metres != 10)
		return;
	if (self->grid_spacing_m == metres)
		return;
	self->grid_spacing_m = metres;
	update_grid(self);
	g_object_notify_by_pspec(G_OBJECT(self), props[PROP_GRID_SPACING]);
}

int lasmap_canvas_get_grid_spacing(LasmapCanvas *self)
{
	g_return_val_if_fail(LASMAP_IS_CANVAS(self), 1);
	return self->grid_spacing_m;
}

/* ------------------------------------------------------------ events */

/* Widget-relative position of an event (its x, y are the scrolled bin
 * window's). */
static void event_position(GtkWidget *widget, double x_root, double y_root,
			   double *wx, double *wy)
{
	int ox, oy;

	gdk_window_get_origin(gtk_widget_get_window(widget), &ox, &oy);
	*wx = x_root - ox, *wy = y_root - oy;
}

static gboolean lasmap_canvas_scroll_event(GtkWidget *widget, GdkEventScroll *ev)
{
	LasmapCanvas *self = LASMAP_CANVAS(widget);
	double factor = 0;
	double wx, wy;

	switch (ev->direction) {
	case GDK_SCROLL_UP: factor = 1.25; break;
	case GDK_SCROLL_DOWN: factor = 1 / 1.25; break;
	case GDK_SCROLL_SMOOTH:
		if (ev->delta_y != 0)
			factor = pow(1.25, -ev->delta_y);
		break;
	default: break;
	}
	if (factor == 0)
		return GDK_EVENT_PROPAGATE;
	event_position(widget, ev->x_root, ev->y_root, &wx, &wy);
	set_zoom_at(self, lasmap_canvas_get_zoom(self) * factor, wx, wy);
	return GDK_EVENT_STOP;
}

static gboolean lasmap_canvas_button_press(GtkWidget *widget, GdkEventButton *ev)
{
	LasmapCanvas *self = LASMAP_CANVAS(widget);

	if (GTK_WIDGET_CLASS(lasmap_canvas_parent_class)->button_press_event(widget, ev))
		return GDK_EVENT_STOP;
	if (ev->type != GDK_BUTTON_PRESS || ev->button > 3)
		return GDK_EVENT_PROPAGATE;
	gtk_widget_grab_focus(widget);
	self->dragging = TRUE;
	self->drag_x = ev->x_root, self->drag_y = ev->y_root;
	return GDK_EVENT_STOP;
}

static gboolean lasmap_canvas_button_release(GtkWidget *widget, GdkEventButton *ev)
{
	LasmapCanvas *self = LASMAP_CANVAS(widget);

	if (self->dragging) {
		self->dragging = FALSE;
		return GDK_EVENT_STOP;
	}
	return GTK_WIDGET_CLASS(lasmap_canvas_parent_class)->button_release_event(widget, ev);
}

static gboolean lasmap_canvas_motion(GtkWidget *widget, GdkEventMotion *ev)
{
	LasmapCanvas *self = LASMAP_CANVAS(widget);
	double u, v, x, y;

	if (self->dragging) {
		GtkAdjustment *ha = gtk_scrollable_get_hadjustment(GTK_SCROLLABLE(widget));
		GtkAdjustment *va = gtk_scrollable_get_vadjustment(GTK_SCROLLABLE(widget));

		gtk_adjustment_set_value(ha, gtk_adjustment_get_value(ha) - (ev->x_root - self->drag_x));
		gtk_adjustment_set_value(va, gtk_adjustment_get_value(va) - (ev->y_root - self->drag_y));
		self->drag_x = ev->x_root, self->drag_y = ev->y_root;
	}
	event_position(widget, ev->x_root, ev->y_root, &u, &v);
	widget_to_units(self, &u, &v);
	lasmap_canvas_units_to_map(u, v, &x, &y);
	g_signal_emit(self, signals[SIG_POINTER_MOVED], 0, x, y);
	GTK_WIDGET_CLASS(lasmap_canvas_parent_class)->motion_notify_event(widget, ev);
	return GDK_EVENT_STOP;
}

static gboolean lasmap_canvas_leave(GtkWidget *widget, GdkEventCrossing *ev)
{
	(void)ev;
	g_signal_emit(widget, signals[SIG_POINTER_LEFT], 0);
	return GDK_EVENT_PROPAGATE;
}

/* ------------------------------------------------------------ GObject */

static void lasmap_canvas_get_property(GObject *object, guint id, GValue *value, GParamSpec *pspec)
{
	LasmapCanvas *self = LASMAP_CANVAS(object);

	switch (id) {
	case PROP_ZOOM: g_value_set_double(value, lasmap_canvas_get_zoom(self)); break;
	case PROP_GRID_VISIBLE: g_value_set_boolean(value, self->grid_visible); break;
	case PROP_GRID_SPACING: g_value_set_int(value, self->grid_spacing_m); break;
	case PROP_LIVE_SCAN_VISIBLE: g_value_set_boolean(value, self->live_visible); break;
	default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
	}
}

static void lasmap_canvas_set_property(GObject *object, guint id, const GValue *value,
				       GParamSpec *pspec)
{
	LasmapCanvas *self = LASMAP_CANVAS(object);

	switch (id) {
	case PROP_ZOOM: lasmap_canvas_set_zoom(self, g_value_get_double(value)); break;
	case PROP_GRID_VISIBLE: lasmap_canvas_set_grid_visible(self, g_value_get_boolean(value)); break;
	case PROP_GRID_SPACING: lasmap_canvas_set_grid_spacing(self, g_value_get_int(value)); break;
	case PROP_LIVE_SCAN_VISIBLE:
		lasmap_canvas_set_live_scan_visible(self, g_value_get_boolean(value));
		break;
	default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
	}
}

static void lasmap_canvas_finalize(GObject *object)
{
	LasmapCanvas *self = LASMAP_CANVAS(object);

	g_hash_table_unref(self->layer_by_id);
	g_hash_table_unref(self->marker_by_id);
	g_array_unref(self->traj);
	g_array_unref(self->buf);
	G_OBJECT_CLASS(lasmap_canvas_parent_class)->finalize(object);
}

static void lasmap_canvas_size_allocate(GtkWidget *widget, GtkAllocation *a)
{
	LasmapCanvas *self = LASMAP_CANVAS(widget);
	gboolean first = !gtk_widget_get_realized(widget) ||
			 g_object_get_data(G_OBJECT(self), "lasmap-centred") == NULL;

	GTK_WIDGET_CLASS(lasmap_canvas_parent_class)->size_allocate(widget, a);
	/* The origin starts in the middle, as the original's. */
	if (first && a->width > 1) {
		g_object_set_data(G_OBJECT(self), "lasmap-centred", GINT_TO_POINTER(1));
		lasmap_canvas_centre(self);
	}
}

static void lasmap_canvas_class_init(LasmapCanvasClass *klass)
{
	GObjectClass *object_class = G_OBJECT_CLASS(klass);
	GtkWidgetClass *widget_class = GTK_WIDGET_CLASS(klass);

	object_class->get_property = lasmap_canvas_get_property;
	object_class->set_property = lasmap_canvas_set_property;
	object_class->finalize = lasmap_canvas_finalize;
	widget_class->scroll_event = lasmap_canvas_scroll_event;
	widget_class->button_press_event = lasmap_canvas_button_press;
	widget_class->button_release_event = lasmap_canvas_button_release;
	widget_class->motion_notify_event = lasmap_canvas_motion;
	widget_class->leave_notify_event = lasmap_canvas_leave;
	widget_class->size_allocate = lasmap_canvas_size_allocate;

	props[PROP_ZOOM] = g_param_spec_double("zoom", "Zoom", "Zoom in percent (100: 1 px = 1 cm)",
					       LASMAP_CANVAS_ZOOM_MIN, LASMAP_CANVAS_ZOOM_MAX, 100.0,
					       G_PARAM_READWRITE | G_PARAM_EXPLICIT_NOTIFY |
						       G_PARAM_STATIC_STRINGS);
	props[PROP_GRID_VISIBLE] = g_param_spec_boolean("grid-visible", "Grid visible",
							"Whether the grid is drawn", TRUE,
							G_PARAM_READWRITE | G_PARAM_EXPLICIT_NOTIFY |
								G_PARAM_STATIC_STRINGS);
	props[PROP_GRID_SPACING] = g_param_spec_int("grid-spacing", "Grid spacing",
						    "Metres between grid lines (1, 2, 5, 10)", 1, 10, 1,
						    G_PARAM_READWRITE | G_PARAM_EXPLICIT_NOTIFY |
							    G_PARAM_STATIC_STRINGS);
	props[PROP_LIVE_SCAN_VISIBLE] = g_param_spec_boolean(
		"live-scan-visible", "Live scan visible", "Whether the live scan is drawn", TRUE,
		G_PARAM_READWRITE | G_PARAM_EXPLICIT_NOTIFY | G_PARAM_STATIC_STRINGS);
	g_object_class_install_properties(object_class, N_PROPS, props);

	signals[SIG_POINTER_MOVED] = g_signal_new("pointer-moved", G_TYPE_FROM_CLASS(klass),
						  G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
						  G_TYPE_NONE, 2, G_TYPE_DOUBLE, G_TYPE_DOUBLE);
	signals[SIG_POINTER_LEFT] = g_signal_new("pointer-left", G_TYPE_FROM_CLASS(klass),
						 G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
						 G_TYPE_NONE, 0);
}

static void lasmap_canvas_init(LasmapCanvas *self)
{
	GooCanvas *canvas = GOO_CANVAS(self);
	GooCanvasItem *root;
	double half;

	self->half_m = INITIAL_HALF_M;
	self->grid_visible = TRUE;
	self->grid_spacing_m = 1;
	self->live_visible = TRUE;
	self->layer_by_id = g_hash_table_new_full(g_str_hash, g_str_equal, g_free, NULL);
	self->marker_by_id = g_hash_table_new(g_direct_hash, g_direct_equal);
	self->traj = g_array_new(FALSE, FALSE, sizeof(lm_pose));
	self->buf = g_array_new(FALSE, FALSE, sizeof(double));

	half = self->half_m * 100;
	g_object_set(canvas, "background-color-rgb", 0xffffff, "anchor", GOO_CANVAS_ANCHOR_CENTER,
		     "automatic-bounds", FALSE, "redraw-when-scrolled", FALSE, NULL);
	goo_canvas_set_bounds(canvas, -half, -half, half, half);
	gtk_widget_add_events(GTK_WIDGET(self), GDK_SCROLL_MASK | GDK_SMOOTH_SCROLL_MASK |
							GDK_POINTER_MOTION_MASK | GDK_BUTTON_PRESS_MASK |
							GDK_BUTTON_RELEASE_MASK | GDK_LEAVE_NOTIFY_MASK);
	gtk_widget_set_can_focus(GTK_WIDGET(self), TRUE);

	root = goo_canvas_get_root_item(canvas);
	self->grid = goo_canvas_grid_new(root, 0, 0, 1, 1, 100, 100, 0, 0,
					 "horz-grid-line-color-rgba", 0xd8d8d8ffu,
					 "vert-grid-line-color-rgba", 0xd8d8d8ffu,
					 "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	self->axis_x = goo_canvas_polyline_new(root, FALSE, 0, "stroke-color-rgba", 0x606060ffu,
					       "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	self->axis_y = goo_canvas_polyline_new(root, FALSE, 0, "stroke-color-rgba", 0x606060ffu,
					       "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	self->label_x = goo_canvas_text_new(root, "x", 0, 0, -1, GOO_CANVAS_ANCHOR_SW,
					    "fill-color-rgba", 0x606060ffu, "font", "Sans 9",
					    "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	self->label_y = goo_canvas_text_new(root, "y", 0, 0, -1, GOO_CANVAS_ANCHOR_NE,
					    "fill-color-rgba", 0x606060ffu, "font", "Sans 9",
					    "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	self->layers = lasmap_cached_group_new(root);
	g_object_set(self->layers, "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	self->trajectory = goo_canvas_polyline_new(root, FALSE, 0,
						   "stroke-color-rgba", LASMAP_COLOUR_TRAJECTORY,
						   "visibility", GOO_CANVAS_ITEM_HIDDEN,
						   "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	self->markers = goo_canvas_group_new(root, "pointer-events", GOO_CANVAS_EVENTS_NONE, NULL);
	self->live = lasmap_points_item_new(root, LASMAP_COLOUR_LIVE_SCAN, DOT_PX);
	self->robot = symbol_new(root, LASMAP_COLOUR_ROBOT, NULL);
	g_object_set(self->robot, "visibility", GOO_CANVAS_ITEM_HIDDEN, NULL);
	update_for_scale(self);
}

GtkWidget *lasmap_canvas_new(void)
{
	return g_object_new(LASMAP_TYPE_CANVAS, NULL);
}
