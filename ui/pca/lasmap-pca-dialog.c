/* LasmapPcaDialog: the scans of a PCA: a file or a simulation. */
#include "config.h"

#include <glib/gi18n.h>

#include "lasmap-pca-dialog.h"

struct _LasmapPcaDialog {
	GtkDialog parent_instance;
	GtkWidget *set_radio;
	GtkWidget *set_chooser;
	GtkWidget *sim_radio;
	GtkWidget *world_chooser;
	GtkWidget *step_spin;
	GtkWidget *heading_spin;
	GtkWidget *beams_combo;
	GtkWidget *error_label;
};

G_DEFINE_TYPE(LasmapPcaDialog, lasmap_pca_dialog, GTK_TYPE_DIALOG)

static void lasmap_pca_dialog_class_init(LasmapPcaDialogClass *klass)
{
	GtkWidgetClass *wc = GTK_WIDGET_CLASS(klass);

	gtk_widget_class_set_template_from_resource(wc, "/org/lasmap/LasMap/lasmap-pca-dialog.ui");
	gtk_widget_class_bind_template_child(wc, LasmapPcaDialog, set_radio);
	gtk_widget_class_bind_template_child(wc, LasmapPcaDialog, set_chooser);
	gtk_widget_class_bind_template_child(wc, LasmapPcaDialog, sim_radio);
	gtk_widget_class_bind_template_child(wc, LasmapPcaDialog, world_chooser);
	gtk_widget_class_bind_template_child(wc, LasmapPcaDialog, step_spin);
	gtk_widget_class_bind_template_child(wc, LasmapPcaDialog, heading_spin);
	gtk_widget_class_bind_template_child(wc, LasmapPcaDialog, beams_combo);
	gtk_widget_class_bind_template_child(wc, LasmapPcaDialog, error_label);
}

static void lasmap_pca_dialog_init(LasmapPcaDialog *self)
{
	gtk_widget_init_template(GTK_WIDGET(self));
}

GtkWidget *lasmap_pca_dialog_new(GtkWindow *parent, const char *world)
{
	LasmapPcaDialog *self = g_object_new(LASMAP_TYPE_PCA_DIALOG, "transient-for", parent,
					     "use-header-bar", FALSE, NULL);

	if (world)
		gtk_file_chooser_set_filename(GTK_FILE_CHOOSER(self->world_chooser), world);
	return GTK_WIDGET(self);
}

static char *chosen(LasmapPcaDialog *self, GtkWidget *chooser, const char *missing)
{
	char *path = gtk_file_chooser_get_filename(GTK_FILE_CHOOSER(chooser));

	if (!path)
		gtk_label_set_text(GTK_LABEL(self->error_label), missing);
	return path;
}

gboolean lasmap_pca_dialog_get_job(LasmapPcaDialog *self, LasmapPcaJob *job)
{
	const char *beams = gtk_combo_box_get_active_id(GTK_COMBO_BOX(self->beams_combo));

	if (gtk_toggle_button_get_active(GTK_TOGGLE_BUTTON(self->set_radio))) {
		job->set_path = chosen(self, self->set_chooser, _("Choose the scan set file."));
		return job->set_path != NULL;
	}
	job->world_path = chosen(self, self->world_chooser, _("Choose the world map."));
	if (!job->world_path)
		return FALSE;
	/* Numbers typed but not yet entered count too. */
	gtk_spin_button_update(GTK_SPIN_BUTTON(self->step_spin));
	gtk_spin_button_update(GTK_SPIN_BUTTON(self->heading_spin));
	job->step_m = gtk_spin_button_get_value(GTK_SPIN_BUTTON(self->step_spin));
	job->angle_step_deg = gtk_spin_button_get_value(GTK_SPIN_BUTTON(self->heading_spin));
	job->beams = g_strcmp0(beams, "181") == 0 ? 181 : 361;
	return TRUE;
}
