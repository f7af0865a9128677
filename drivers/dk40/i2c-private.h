/* Internals shared by the bus and its backends (drivers/dk40). */
#ifndef LM_I2C_PRIVATE_H
#define LM_I2C_PRIVATE_H

#include "lm-i2c.h"

/* The backend context of @p bus if its operations are @p ops, else NULL:
 * how a backend recognises its own buses. */
void *lm__i2c_ctx(lm_i2c_bus *bus, const lm_i2c_ops *ops);

#endif
