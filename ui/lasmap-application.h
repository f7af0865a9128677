/* LasmapApplication: the GtkApplication of `lasmap`: its command line
 * (--server, --demo, --world), the application actions (quit, about, the
 * user manual), accelerators, the CSS, and the demo server's lifetime. */
#ifndef LASMAP_APPLICATION_H
#define LASMAP_APPLICATION_H

#include <gtk/gtk.h>

G_BEGIN_DECLS

#define LASMAP_TYPE_APPLICATION (lasmap_application_get_type())
G_DECLARE_FINAL_TYPE(LasmapApplication, lasmap_application, LASMAP, APPLICATION,
		     GtkApplication)

LasmapApplication *lasmap_application_new(void);

G_END_DECLS

#endif
