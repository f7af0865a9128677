/* LasmapTaskBar: progress and Cancel of a worker thread's task. */
#include "config.h"

#include <glib/gi18n.h>

#include "lasmap-task-bar.h"

struct _LasmapTaskBar {
	GtkBox parent_instance;
	GtkWidget *label;
	GtkWidget *bar;
	GtkWidget *cancel;
	GCancellable *cancellable;
};

G_DEFINE_TYPE(LasmapTaskBar, lasmap_task_bar, GTK_TYPE_BOX)

static void on_cancel(GtkButton *b, gpointer data)
{
	LasmapTaskBar *self = data;

	(void)b;
	if (self->cancellable)
		g_cancellable_cancel(self->cancellable);
	gtk_widget_set_sensitive(self->cancel, FALSE);
	gtk_label_set_text(GTK_LABEL(self->label), _("Cancelling…"));
}

static void lasmap_task_bar_dispose(GObject *obj)
{
	g_clear_object(&LASMAP_TASK_BAR(obj)->cancellable);
	G_OBJECT_CLASS(lasmap_task_bar_parent_class)->dispose(obj);
}

static void lasmap_task_bar_class_init(LasmapTaskBarClass *klass)
{
	G_OBJECT_CLASS(klass)->dispose = lasmap_task_bar_dispose;
}

static void lasmap_task_bar_init(LasmapTaskBar *self)
{
	gtk_orientable_set_orientation(GTK_ORIENTABLE(self), GTK_ORIENTATION_HORIZONTAL);
	gtk_box_set_spacing(GTK_BOX(self), 6);
	self->label = gtk_label_new(NULL);
	self->bar = gtk_progress_bar_new();
	gtk_progress_bar_set_show_text(GTK_PROGRESS_BAR(self->bar), TRUE);
	gtk_widget_set_size_request(self->bar, 180, -1);
	gtk_widget_set_valign(self->bar, GTK_ALIGN_CENTER);
	self->cancel = gtk_button_new_with_mnemonic(_("_Cancel"));
	atk_object_set_name(gtk_widget_get_accessible(self->bar), _("Progress"));
	atk_object_set_name(gtk_widget_get_accessible(self->cancel), _("Cancel the computation"));
	g_signal_connect(self->cancel, "clicked", G_CALLBACK(on_cancel), self);
	gtk_box_pack_start(GTK_BOX(self), self->label, FALSE, FALSE, 0);
	gtk_box_pack_start(GTK_BOX(self), self->bar, FALSE, FALSE, 0);
	gtk_box_pack_start(GTK_BOX(self), self->cancel, FALSE, FALSE, 0);
	gtk_widget_show(self->label);
	gtk_widget_show(self->bar);
	gtk_widget_show(self->cancel);
	gtk_widget_set_no_show_all(GTK_WIDGET(self), TRUE);
}

GtkWidget *lasmap_task_bar_new(void)
{
	return g_object_new(LASMAP_TYPE_TASK_BAR, NULL);
}

void lasmap_task_bar_start(LasmapTaskBar *self, const char *what, GCancellable *cancellable)
{
	g_set_object(&self->cancellable, cancellable);
	gtk_label_set_text(GTK_LABEL(self->label), what);
	gtk_progress_bar_set_fraction(GTK_PROGRESS_BAR(self->bar), 0.0);
	gtk_progress_bar_set_text(GTK_PROGRESS_BAR(self->bar), NULL);
	gtk_widget_set_sensitive(self->cancel, cancellable != NULL);
	gtk_widget_show(GTK_WIDGET(self));
}

void lasmap_task_bar_progress(LasmapTaskBar *self, double fraction, const char *text)
{
	gtk_progress_bar_set_fraction(GTK_PROGRESS_BAR(self->bar), CLAMP(fraction, 0.0, 1.0));
	gtk_progress_bar_set_text(GTK_PROGRESS_BAR(self->bar), text);
}

void lasmap_task_bar_finish(LasmapTaskBar *self)
{
	g_clear_object(&self->cancellable);
	gtk_widget_hide(GTK_WIDGET(self));
}

gboolean lasmap_task_bar_busy(LasmapTaskBar *self)
{
	return gtk_widget_get_visible(GTK_WIDGET(self));
}
