/* LasmapAlignPanel: histograms and correlations of the pending alignment. */
#include "config.h"

#include <math.h>

#include <glib/gi18n.h>
#include <lasmap/pose.h>

#include "lasmap-align-panel.h"
#include "lasmap-estimate.h"

struct _LasmapAlignPanel {
	GtkBox parent_instance;
	GtkWidget *plot;
	GtkWidget *result;
	LasmapSession *session;
	gulong changed_id;
};

G_DEFINE_TYPE(LasmapAlignPanel, lasmap_align_panel, GTK_TYPE_BOX)

typedef struct {
	lm_curve c;
	double r, g, b;
	const char *name;
} Series;

/* The original's colours: reference black, second photoscan magenta. */
#define REF_RGB 0.0, 0.0, 0.0
#define CUR_RGB 0.85, 0.0, 0.85
#define XCORR_RGB 0.1, 0.3, 0.9
#define YCORR_RGB 0.0, 0.6, 0.2

static void curve_range(const lm_curve *c, double *xmin, double *xmax, double *vmax)
{
	size_t i;

	if (c->n == 0)
		return;
	*xmin = fmin(*xmin, c->x0);
	*xmax = fmax(*xmax, c->x0 + (double)(c->n - 1) * c->dx);
	for (i = 0; i < c->n; i++)
		if (isfinite(c->values[i]))
			*vmax = fmax(*vmax, c->values[i]);
}

static void plot_label(cairo_t *cr, double x, double y, const char *text, double align)
{
	cairo_text_extents_t e;

	cairo_text_extents(cr, text, &e);
	cairo_move_to(cr, x - align * e.x_advance, y);
	cairo_show_text(cr, text);
}

typedef struct {
	double at;          /* abscissa (NAN = none) */
	const char *name;   /* shown before the value */
} Mark;

/* One plot: its series scaled together, a frame, the abscissa's ends and
 * zero, and a red mark at each of @marks. */
static void draw_plot(cairo_t *cr, double x, double y, double w, double h,
		      const char *title, const Series *s, int ns,
		      const Mark *marks, int nmarks, const char *unit)
{
	double xmin = INFINITY, xmax = -INFINITY, vmax = 0.0;
	double px = x + 8, py = y + 16, pw = w - 16, ph = h - 34;
	char buf[64];
	int i, k;

	for (i = 0; i < ns; i++)
		curve_range(&s[i].c, &xmin, &xmax, &vmax);
	cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
	cairo_set_font_size(cr, 11);
	plot_label(cr, x + 8, y + 11, title, 0.0);
	for (i = 0, k = 0; i < ns; i++) {
		/* Legend, right-aligned in the series' colour. */
		cairo_set_source_rgb(cr, s[i].r, s[i].g, s[i].b);
		plot_label(cr, x + w - 8 - k, y + 11, s[i].name, 1.0);
		k += 90;
	}
	cairo_set_source_rgb(cr, 0.97, 0.97, 0.97);
	cairo_rectangle(cr, px, py, pw, ph);
	cairo_fill_preserve(cr);
	cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
	cairo_set_line_width(cr, 1.0);
	cairo_stroke(cr);
	if (!(xmax > xmin) || vmax <= 0.0)
		return;
#define SX(v) (px + ((v) - xmin) / (xmax - xmin) * pw)
#define SY(v) (py + ph - (v) / vmax * (ph - 4))
	if (xmin < 0 && xmax > 0) {
		cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
		cairo_move_to(cr, SX(0.0), py);
		cairo_line_to(cr, SX(0.0), py + ph);
		cairo_stroke(cr);
	}
	cairo_set_line_width(cr, 1.2);
	for (i = 0; i < ns; i++) {
		size_t j;
		int pen = 0;

		cairo_set_source_rgb(cr, s[i].r, s[i].g, s[i].b);
		for (j = 0; j < s[i].c.n; j++) {
			double v = s[i].c.values[j], a = s[i].c.x0 + (double)j * s[i].c.dx;

			if (!isfinite(v)) {
				pen = 0;
				continue;
			}
			if (pen)
				cairo_line_to(cr, SX(a), SY(fmax(v, 0.0)));
			else
				cairo_move_to(cr, SX(a), SY(fmax(v, 0.0)));
			pen = 1;
		}
		cairo_stroke(cr);
	}
	cairo_set_source_rgb(cr, 0.9, 0.0, 0.0);
	cairo_set_line_width(cr, 1.5);
	for (i = 0; i < nmarks; i++) {
		double mx = marks[i].at;

		if (!isfinite(mx) || mx < xmin || mx > xmax)
			continue;
		cairo_move_to(cr, SX(mx), py);
		cairo_line_to(cr, SX(mx), py + ph);
		cairo_stroke(cr);
		/* The number in the user's locale: it is for reading. Labels on
		 * the right half go to the left of their line. */
		g_snprintf(buf, sizeof buf, "%s %.2f %s", marks[i].name, mx, unit);
		if (SX(mx) > px + pw / 2)
			plot_label(cr, SX(mx) - 3, py + 12 + 12 * i, buf, 1.0);
		else
			plot_label(cr, SX(mx) + 3, py + 12 + 12 * i, buf, 0.0);
	}
	cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
	g_snprintf(buf, sizeof buf, "%g %s", xmin, unit);
	plot_label(cr, px, py + ph + 13, buf, 0.0);
	g_snprintf(buf, sizeof buf, "%g %s", xmax, unit);
	plot_label(cr, px + pw, py + ph + 13, buf, 1.0);
	if (xmin < 0 && xmax > 0)
		plot_label(cr, SX(0.0), py + ph + 13, "0", 0.5);
#undef SX
#undef SY
}

static gboolean get_curve(const lm_aligner *a, lm_align_curve which, lm_curve *out)
{
	if (lm_aligner_curve(out, a, which) < 0) {
		out->n = 0;
		return FALSE;
	}
	return TRUE;
}

static gboolean on_draw(GtkWidget *w, cairo_t *cr, gpointer data)
{
	LasmapAlignPanel *self = data;
	const lm_aligner *a = self->session ? lasmap_session_aligner(self->session) : NULL;
	const lm_align_result *r = self->session ? lasmap_session_alignment(self->session) : NULL;
	double W = gtk_widget_get_allocated_width(w), H = gtk_widget_get_allocated_height(w);
	Series s[2];
	Mark marks[2];
	double cm, sm;

	cairo_set_source_rgb(cr, 1, 1, 1);
	cairo_paint(cr);
	if (!a || !r)
		return TRUE;
	/* 4.4/4.7: both angle histograms. */
	get_curve(a, LM_CURVE_ANGLE_HIST_REF, &s[0].c);
	s[0] = (Series){ s[0].c, REF_RGB, _("first") };
	get_curve(a, LM_CURVE_ANGLE_HIST_CUR, &s[1].c);
	s[1] = (Series){ s[1].c, CUR_RGB, _("second") };
	marks[0] = (Mark){ LM_RAD2DEG(r->main_direction), _("main direction") };
	draw_plot(cr, 0, 0, W, H / 3, _("Angle histograms"), s, 2, marks, 1, "°");
	/* 4.8: the correlation against the rotation; the rotation found
	 * (the refined method may have moved it off the peak it started
	 * from, which is marked too). */
	get_curve(a, LM_CURVE_ANGLE_XCORR, &s[0].c);
	s[0] = (Series){ s[0].c, XCORR_RGB, _("correlation") };
	marks[0] = (Mark){ LM_RAD2DEG(r->pose.theta), _("rotation") };
	marks[1] = (Mark){ LM_RAD2DEG(r->rotation_peak), _("from peak") };
	if (fabs(marks[1].at - marks[0].at) < 0.5)
		marks[1].at = NAN;
	draw_plot(cr, 0, H / 3, W, H / 3, _("Rotation (cross-correlation)"), s, 1, marks, 2, "°");
	/* The shifts along the main direction and across it: the curves are
	 * in the frame turned by -main_direction, where the shift is that
	 * rotation of the pose's translation. */
	get_curve(a, LM_CURVE_X_XCORR, &s[0].c);
	s[0] = (Series){ s[0].c, XCORR_RGB, "x" };
	get_curve(a, LM_CURVE_Y_XCORR, &s[1].c);
	s[1] = (Series){ s[1].c, YCORR_RGB, "y" };
	cm = cos(-r->main_direction);
	sm = sin(-r->main_direction);
	marks[0] = (Mark){ cm * r->pose.x - sm * r->pose.y, "x" };
	marks[1] = (Mark){ sm * r->pose.x + cm * r->pose.y, "y" };
	draw_plot(cr, 0, 2 * H / 3, W, H / 3, _("Translation (cross-correlation)"), s, 2,
		  marks, 2, "m");
	return TRUE;
}

static void update(LasmapAlignPanel *self)
{
	const lm_align_result *r = self->session ? lasmap_session_alignment(self->session) : NULL;
	g_autofree char *text = NULL;
	double x, y, deg;

	if (!r) {
		gtk_label_set_text(GTK_LABEL(self->result), "");
		gtk_widget_queue_draw(self->plot);
		return;
	}
	lasmap_estimate_from_pose(&r->pose, &x, &y, &deg);
	/* The original's terms, as the estimate was typed. */
	text = g_strdup_printf(_("x %.3f m (right), y %.3f m (forward), angle %.2f° (clockwise)\n"
				 "score %.0f %% (%zu of %zu points on the first photoscan)"),
			       x, y, deg, 100.0 * r->score, r->matched, r->points);
	gtk_label_set_text(GTK_LABEL(self->result), text);
	gtk_widget_queue_draw(self->plot);
}

static void on_changed(LasmapSession *s, guint what, gpointer data)
{
	(void)s;
	if (what & LASMAP_SESSION_ALIGNMENT)
		update(data);
}

void lasmap_align_panel_set_session(LasmapAlignPanel *self, LasmapSession *session)
{
	if (self->session) {
		g_signal_handler_disconnect(self->session, self->changed_id);
		g_clear_object(&self->session);
	}
	if (session) {
		self->session = g_object_ref(session);
		self->changed_id = g_signal_connect(session, "changed", G_CALLBACK(on_changed), self);
	}
	update(self);
}

static void lasmap_align_panel_dispose(GObject *obj)
{
	LasmapAlignPanel *self = LASMAP_ALIGN_PANEL(obj);

	/* Let go of the session without touching the children any more. */
	if (self->session) {
		g_signal_handler_disconnect(self->session, self->changed_id);
		g_clear_object(&self->session);
	}
	G_OBJECT_CLASS(lasmap_align_panel_parent_class)->dispose(obj);
}

static void lasmap_align_panel_class_init(LasmapAlignPanelClass *klass)
{
	GtkWidgetClass *wc = GTK_WIDGET_CLASS(klass);

	G_OBJECT_CLASS(klass)->dispose = lasmap_align_panel_dispose;
	gtk_widget_class_set_template_from_resource(wc, "/org/lasmap/LasMap/lasmap-align-panel.ui");
	gtk_widget_class_bind_template_child(wc, LasmapAlignPanel, plot);
	gtk_widget_class_bind_template_child(wc, LasmapAlignPanel, result);
}

static void lasmap_align_panel_init(LasmapAlignPanel *self)
{
	gtk_widget_init_template(GTK_WIDGET(self));
	g_signal_connect(self->plot, "draw", G_CALLBACK(on_draw), self);
}

GtkWidget *lasmap_align_panel_new(void)
{
	return g_object_new(LASMAP_TYPE_ALIGN_PANEL, NULL);
}
