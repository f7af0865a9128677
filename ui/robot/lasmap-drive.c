/* LasmapDrive: pad motions to robot commands; see lasmap-drive.h. */
#include "config.h"

#include "lasmap-drive.h"

/* Used when the server does not say (its Welcome has the motors). */
#define DEFAULT_MAX_WHEEL_MPS 0.5
#define DEFAULT_WHEEL_BASE_M 0.4
#define DEFAULT_CURVE 0.5 /* the original's CURVE_PERCENT */

struct _LasmapDrive {
	GObject parent_instance;
	LasmapConnection *conn;
	LasmapDriveKind kind;
	double speed_pct;
	int linear, turn;
};

G_DEFINE_TYPE(LasmapDrive, lasmap_drive, G_TYPE_OBJECT)

void lasmap_drive_wheels(int linear, int turn, double curve, double *left, double *right)
{
	linear = CLAMP(linear, -1, 1), turn = CLAMP(turn, -1, 1);
	if (linear == 0) { /* spin on the spot; turn 1 is counter-clockwise */
		*left = -turn, *right = turn;
		return;
	}
	*left = *right = linear;
	if (turn > 0)
		*left *= curve;
	else if (turn < 0)
		*right *= curve;
}

static lm_pad_cmd pad_of(int linear, int turn)
{
	static const lm_pad_cmd table[3][3] = {
		/* turn: right (-1), none, left (1) */
		{ LM_PAD_BACK_RIGHT, LM_PAD_BACK, LM_PAD_BACK_LEFT },       /* back */
		{ LM_PAD_RIGHT, LM_PAD_STOP, LM_PAD_LEFT },                 /* spin */
		{ LM_PAD_FORWARD_RIGHT, LM_PAD_FORWARD, LM_PAD_FORWARD_LEFT } /* forward */
	};

	return table[CLAMP(linear, -1, 1) + 1][CLAMP(turn, -1, 1) + 1];
}

static int send_motion(LasmapDrive *self)
{
	lm_client_server_info info;
	lm_client *c;
	double vmax = DEFAULT_MAX_WHEEL_MPS, base = DEFAULT_WHEEL_BASE_M, curve = DEFAULT_CURVE;
	double l, r, f;

	if (!self->conn || !(c = lasmap_connection_get_client(self->conn)))
		return LM_ENODEV;
	if (self->linear == 0 && self->turn == 0)
		return lm_client_stop(c);
	if (self->kind == LASMAP_DRIVE_REAL)
		return lm_client_pad(c, pad_of(self->linear, self->turn), self->speed_pct);
	if (lasmap_connection_get_info(self->conn, &info) && info.has_motors) {
		if (info.motors.max_wheel_speed_mps > 0)
			vmax = info.motors.max_wheel_speed_mps *
			       (info.motors.speed_limit > 0 ? info.motors.speed_limit : 1.0);
		if (info.motors.wheel_base_m > 0)
			base = info.motors.wheel_base_m;
		if (info.motors.curve_percent > 0 && info.motors.curve_percent <= 1)
			curve = info.motors.curve_percent;
	}
	lasmap_drive_wheels(self->linear, self->turn, curve, &l, &r);
	f = vmax * self->speed_pct / 100.0;
	return lm_client_velocity(c, f * (l + r) / 2.0, f * (r - l) / base);
}

void lasmap_drive_set_connection(LasmapDrive *self, LasmapConnection *conn)
{
	g_return_if_fail(LASMAP_IS_DRIVE(self));
	self->linear = self->turn = 0;
	g_set_object(&self->conn, conn);
}

void lasmap_drive_set_kind(LasmapDrive *self, LasmapDriveKind kind)
{
	g_return_if_fail(LASMAP_IS_DRIVE(self));
	if (self->kind == kind)
		return;
	self->kind = kind;
	if (lasmap_drive_is_moving(self))
		send_motion(self);
}

void lasmap_drive_set_speed(LasmapDrive *self, double percent)
{
	g_return_if_fail(LASMAP_IS_DRIVE(self));
	self->speed_pct = CLAMP(percent, 0.0, 100.0);
	if (lasmap_drive_is_moving(self))
		send_motion(self);
}

int lasmap_drive_set_motion(LasmapDrive *self, int linear, int turn)
{
	g_return_val_if_fail(LASMAP_IS_DRIVE(self), LM_EINVAL);
	linear = CLAMP(linear, -1, 1), turn = CLAMP(turn, -1, 1);
	if (linear == self->linear && turn == self->turn && (linear || turn))
		return 0; /* held: the client refreshes it */
	self->linear = linear, self->turn = turn;
	return send_motion(self);
}

int lasmap_drive_stop(LasmapDrive *self)
{
	g_return_val_if_fail(LASMAP_IS_DRIVE(self), LM_EINVAL);
	self->linear = self->turn = 0;
	return send_motion(self);
}

gboolean lasmap_drive_is_moving(LasmapDrive *self)
{
	g_return_val_if_fail(LASMAP_IS_DRIVE(self), FALSE);
	return self->linear != 0 || self->turn != 0;
}

static void lasmap_drive_dispose(GObject *object)
{
	g_clear_object(&LASMAP_DRIVE(object)->conn);
	G_OBJECT_CLASS(lasmap_drive_parent_class)->dispose(object);
}

static void lasmap_drive_class_init(LasmapDriveClass *klass)
{
	G_OBJECT_CLASS(klass)->dispose = lasmap_drive_dispose;
}

static void lasmap_drive_init(LasmapDrive *self)
{
	self->speed_pct = 50.0;
}

LasmapDrive *lasmap_drive_new(void)
{
	return g_object_new(LASMAP_TYPE_DRIVE, NULL);
}
