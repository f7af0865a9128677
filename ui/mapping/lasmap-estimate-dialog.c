/* LasmapEstimateDialog: figure 3.3 of the original, the estimate. */
#include "config.h"

#include <math.h>

#include <glib/gi18n.h>

#include "lasmap-estimate.h"
#include "lasmap-estimate-dialog.h"

struct _LasmapEstimateDialog {
	GtkDialog parent_instance;
	GtkWidget *x_entry;
	GtkWidget *y_entry;
	GtkWidget *angle_entry;
	GtkWidget *method_combo;
	GtkWidget *odometry_button;
	GtkWidget *error_label;
	gboolean have_odometry;
	lm_pose odometry;
};

G_DEFINE_TYPE(LasmapEstimateDialog, lasmap_estimate_dialog, GTK_TYPE_DIALOG)

static void set_number(GtkWidget *entry, double v, int digits)
{
	char buf[32];

	/* In the user's locale, as they would type it. */
	g_snprintf(buf, sizeof buf, "%.*f", digits, v);
	gtk_entry_set_text(GTK_ENTRY(entry), buf);
}

static void on_use_odometry(LasmapEstimateDialog *self)
{
	double x, y, deg;

	if (!self->have_odometry)
		return;
	lasmap_estimate_from_pose(&self->odometry, &x, &y, &deg);
	set_number(self->x_entry, x, 2);
	set_number(self->y_entry, y, 2);
	set_number(self->angle_entry, deg, 1);
}

static void lasmap_estimate_dialog_class_init(LasmapEstimateDialogClass *klass)
{
	GtkWidgetClass *wc = GTK_WIDGET_CLASS(klass);

	gtk_widget_class_set_template_from_resource(wc, "/org/lasmap/LasMap/lasmap-estimate-dialog.ui");
	gtk_widget_class_bind_template_child(wc, LasmapEstimateDialog, x_entry);
	gtk_widget_class_bind_template_child(wc, LasmapEstimateDialog, y_entry);
	gtk_widget_class_bind_template_child(wc, LasmapEstimateDialog, angle_entry);
	gtk_widget_class_bind_template_child(wc, LasmapEstimateDialog, method_combo);
	gtk_widget_class_bind_template_child(wc, LasmapEstimateDialog, odometry_button);
	gtk_widget_class_bind_template_child(wc, LasmapEstimateDialog, error_label);
	gtk_widget_class_bind_template_callback(wc, on_use_odometry);
}

static void lasmap_estimate_dialog_init(LasmapEstimateDialog *self)
{
	gtk_widget_init_template(GTK_WIDGET(self));
}

GtkWidget *lasmap_estimate_dialog_new(GtkWindow *parent, const lm_pose *odometry)
{
	LasmapEstimateDialog *self = g_object_new(LASMAP_TYPE_ESTIMATE_DIALOG,
						  "transient-for", parent,
						  "use-header-bar", FALSE, NULL);

	if (odometry && isfinite(odometry->x)) {
		self->have_odometry = TRUE;
		self->odometry = *odometry;
		gtk_widget_show(self->odometry_button);
	}
	return GTK_WIDGET(self);
}

static gboolean field(LasmapEstimateDialog *self, GtkWidget *entry, const char *name,
		      double *out)
{
	g_autofree char *msg = NULL;

	if (lasmap_estimate_parse(gtk_entry_get_text(GTK_ENTRY(entry)), out))
		return TRUE;
	msg = g_strdup_printf(_("%s is not a number."), name);
	gtk_label_set_text(GTK_LABEL(self->error_label), msg);
	gtk_widget_grab_focus(entry);
	return FALSE;
}

gboolean lasmap_estimate_dialog_get(LasmapEstimateDialog *self, lm_pose *estimate,
				    lm_align_method *method)
{
	double x, y, a;
	const char *id;

	if (!field(self, self->x_entry, _("The estimate in x"), &x) ||
	    !field(self, self->y_entry, _("The estimate in y"), &y) ||
	    !field(self, self->angle_entry, _("The angular estimate"), &a))
		return FALSE;
	gtk_label_set_text(GTK_LABEL(self->error_label), "");
	*estimate = lasmap_estimate_to_pose(x, y, a);
	id = gtk_combo_box_get_active_id(GTK_COMBO_BOX(self->method_combo));
	*method = g_strcmp0(id, "histogram") == 0 ? LM_ALIGN_HISTOGRAM : LM_ALIGN_REFINED;
	return TRUE;
}

void lasmap_estimate_dialog_set_method(LasmapEstimateDialog *self, lm_align_method method)
{
	gtk_combo_box_set_active_id(GTK_COMBO_BOX(self->method_combo),
				    method == LM_ALIGN_HISTOGRAM ? "histogram" : "refined");
}
