/* LasmapSessionView: the session drawn on the canvas. */
#include "config.h"

#include "lasmap-session-view.h"

struct _LasmapSessionView {
	GObject parent_instance;
	LasmapSession *session;
	LasmapCanvas *canvas;     /* weak: the window owns it */
	gulong changed_id;
	size_t map_drawn;         /* scans of the map already on the canvas */
};

G_DEFINE_TYPE(LasmapSessionView, lasmap_session_view, G_TYPE_OBJECT)

static void draw_photoscans(LasmapSessionView *self)
{
	guint n = lasmap_session_photoscan_count(self->session);
	static const char *const ids[2] = { LASMAP_LAYER_PHOTOSCAN_1, LASMAP_LAYER_PHOTOSCAN_2 };
	static const guint32 colours[2] = { LASMAP_COLOUR_FIRST_PHOTOSCAN,
					    LASMAP_COLOUR_SECOND_PHOTOSCAN };
	guint i;

	for (i = 0; i < 2; i++) {
		if (i < n) {
			lm_pose p = lasmap_session_photoscan_pose(self->session, i);

			lasmap_canvas_set_layer_scan(self->canvas, ids[i],
						     lasmap_session_photoscan(self->session, i),
						     &p, colours[i]);
			/* Photoscans over the map, the second over the first. */
			lasmap_canvas_raise_layer(self->canvas, ids[i]);
		} else {
			lasmap_canvas_remove_layer(self->canvas, ids[i]);
		}
	}
}

static void draw_map(LasmapSessionView *self)
{
	const lm_map *m = lasmap_session_map(self->session);
	size_t n = lm_map_count(m);

	if (n < self->map_drawn || n == 0) {
		/* Cleared, or replaced by Open map. */
		lasmap_canvas_remove_layer(self->canvas, LASMAP_LAYER_MAP);
		self->map_drawn = 0;
	}
	if (self->map_drawn == 0 && n > 0) {
		lasmap_canvas_set_layer_map(self->canvas, LASMAP_LAYER_MAP, m,
					    LASMAP_COLOUR_GLOBAL_MAP);
		self->map_drawn = n;
	}
	for (; self->map_drawn < n; self->map_drawn++) {
		lm_pose p = lm_map_pose(m, self->map_drawn);

		/* Only the new scan's points are added. */
		lasmap_canvas_append_layer_scan(self->canvas, LASMAP_LAYER_MAP,
						lm_map_scan(m, self->map_drawn), &p,
						LASMAP_COLOUR_GLOBAL_MAP);
	}
}

static void draw_robot(LasmapSessionView *self)
{
	gsize n;
	const lm_pose *t = lasmap_session_trajectory(self->session, &n);
	lm_pose p;

	lasmap_canvas_set_trajectory(self->canvas, t, n);
	if (lasmap_session_robot_pose(self->session, &p))
		lasmap_canvas_set_robot_pose(self->canvas, &p);
	else
		lasmap_canvas_set_robot_pose(self->canvas, NULL);
}

static void on_changed(LasmapSession *s, guint what, gpointer data)
{
	LasmapSessionView *self = data;

	(void)s;
	if (!self->canvas)
		return;
	if (what & LASMAP_SESSION_MAP)
		draw_map(self);
	if (what & (LASMAP_SESSION_PHOTOSCANS | LASMAP_SESSION_MAP))
		draw_photoscans(self);
	if (what & LASMAP_SESSION_ROBOT)
		draw_robot(self);
}

static void lasmap_session_view_dispose(GObject *obj)
{
	LasmapSessionView *self = LASMAP_SESSION_VIEW(obj);

	if (self->session) {
		g_signal_handler_disconnect(self->session, self->changed_id);
		g_clear_object(&self->session);
	}
	if (self->canvas)
		g_object_remove_weak_pointer(G_OBJECT(self->canvas), (gpointer *)&self->canvas);
	self->canvas = NULL;
	G_OBJECT_CLASS(lasmap_session_view_parent_class)->dispose(obj);
}

static void lasmap_session_view_class_init(LasmapSessionViewClass *klass)
{
	G_OBJECT_CLASS(klass)->dispose = lasmap_session_view_dispose;
}

static void lasmap_session_view_init(LasmapSessionView *self)
{
	(void)self;
}

LasmapSessionView *lasmap_session_view_new(LasmapSession *session, LasmapCanvas *canvas)
{
	LasmapSessionView *self = g_object_new(LASMAP_TYPE_SESSION_VIEW, NULL);

	self->session = g_object_ref(session);
	self->canvas = canvas;
	g_object_add_weak_pointer(G_OBJECT(canvas), (gpointer *)&self->canvas);
	self->changed_id = g_signal_connect(session, "changed", G_CALLBACK(on_changed), self);
	on_changed(session, ~0u, self);
	return self;
}
