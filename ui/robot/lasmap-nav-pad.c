/* LasmapNavPad: ten buttons on a 3 x 4 grid; see lasmap-nav-pad.h. */
#include "config.h"

#include <glib/gi18n.h>

#include "lasmap-nav-pad.h"

struct _LasmapNavPad {
	GtkGrid parent_instance;
};

G_DEFINE_TYPE(LasmapNavPad, lasmap_nav_pad, GTK_TYPE_GRID)

enum { SIG_DRIVE, SIG_RELEASE, N_SIGNALS };
static guint signals[N_SIGNALS];

typedef struct pad_button {
	const char *glyph;  /* NULL: a blank button */
	const char *name;   /* accessible name and tooltip */
	int linear, turn;
	int col, row, width;
} pad_button;

/* Numbered 1..10 left to right, top to bottom, as in the manual. */
static const pad_button buttons[] = {
	{ "\u2196", N_("Forward left"), 1, 1, 0, 0, 1 },
	{ "\u2191", N_("Forward"), 1, 0, 1, 0, 2 },
	{ "\u2197", N_("Forward right"), 1, -1, 3, 0, 1 },
	{ NULL, NULL, 0, 0, 0, 1, 1 },
	{ "\u21ba", N_("Spin left"), 0, 1, 1, 1, 1 },
	{ "\u21bb", N_("Spin right"), 0, -1, 2, 1, 1 },
	{ NULL, NULL, 0, 0, 3, 1, 1 },
	{ "\u2199", N_("Back left"), -1, 1, 0, 2, 1 },
	{ "\u2193", N_("Back"), -1, 0, 1, 2, 2 },
	{ "\u2198", N_("Back right"), -1, -1, 3, 2, 1 },
};

static const pad_button *button_of(GtkWidget *w)
{
	return g_object_get_data(G_OBJECT(w), "lasmap-pad");
}

static gboolean on_press(GtkWidget *w, GdkEventButton *ev, LasmapNavPad *self)
{
	const pad_button *b = button_of(w);

	if (ev->type == GDK_BUTTON_PRESS && ev->button == GDK_BUTTON_PRIMARY)
		g_signal_emit(self, signals[SIG_DRIVE], 0, b->linear, b->turn);
	return GDK_EVENT_PROPAGATE; /* the button still shows it is pressed */
}

static gboolean on_release(GtkWidget *w, GdkEventButton *ev, LasmapNavPad *self)
{
	(void)w;
	if (ev->button == GDK_BUTTON_PRIMARY)
		g_signal_emit(self, signals[SIG_RELEASE], 0);
	return GDK_EVENT_PROPAGATE;
}

/* Keyboard activation (Space/Enter on a focused button, AT-SPI "click"):
 * no release will come, so it drives until Stop, as the original's pad. */
static void on_clicked(GtkWidget *w, LasmapNavPad *self)
{
	const pad_button *b = button_of(w);
	GdkEvent *ev = gtk_get_current_event();
	gboolean from_pointer = ev && (ev->type == GDK_BUTTON_RELEASE);

	if (ev)
		gdk_event_free(ev);
	if (!from_pointer)
		g_signal_emit(self, signals[SIG_DRIVE], 0, b->linear, b->turn);
}

static void lasmap_nav_pad_class_init(LasmapNavPadClass *klass)
{
	GtkWidgetClass *widget_class = GTK_WIDGET_CLASS(klass);

	signals[SIG_DRIVE] = g_signal_new("drive", G_TYPE_FROM_CLASS(klass), G_SIGNAL_RUN_LAST,
					  0, NULL, NULL, NULL, G_TYPE_NONE, 2, G_TYPE_INT,
					  G_TYPE_INT);
	signals[SIG_RELEASE] = g_signal_new("release", G_TYPE_FROM_CLASS(klass),
					    G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
					    G_TYPE_NONE, 0);
	gtk_widget_class_set_css_name(widget_class, "navpad");
}

static void lasmap_nav_pad_init(LasmapNavPad *self)
{
	GtkGrid *grid = GTK_GRID(self);
	size_t i;

	gtk_grid_set_row_spacing(grid, 2);
	gtk_grid_set_column_spacing(grid, 2);
	gtk_grid_set_column_homogeneous(grid, TRUE);
	gtk_grid_set_row_homogeneous(grid, TRUE);
	gtk_style_context_add_class(gtk_widget_get_style_context(GTK_WIDGET(self)), "nav-pad");
	for (i = 0; i < G_N_ELEMENTS(buttons); i++) {
		const pad_button *b = &buttons[i];
		GtkWidget *w = gtk_button_new_with_label(b->glyph ? b->glyph : "");

		if (b->glyph) {
			atk_object_set_name(gtk_widget_get_accessible(w), _(b->name));
			gtk_widget_set_tooltip_text(w, _(b->name));
			g_object_set_data(G_OBJECT(w), "lasmap-pad", (gpointer)b);
			g_signal_connect(w, "button-press-event", G_CALLBACK(on_press), self);
			g_signal_connect(w, "button-release-event", G_CALLBACK(on_release), self);
			g_signal_connect(w, "clicked", G_CALLBACK(on_clicked), self);
		} else {
			/* The original's two buttons without a function. */
			gtk_widget_set_sensitive(w, FALSE);
			atk_object_set_name(gtk_widget_get_accessible(w), _("No function"));
		}
		gtk_widget_set_can_focus(w, b->glyph != NULL);
		gtk_grid_attach(grid, w, b->col, b->row, b->width, 1);
		gtk_widget_show(w);
	}
}

GtkWidget *lasmap_nav_pad_new(void)
{
	return g_object_new(LASMAP_TYPE_NAV_PAD, NULL);
}
