/// The motion module's explicit instantiations for LieFixed (motion_instances.inc).
#define LIEACT_INSTANCE_SCALAR LieFixed
#define LIEACT_INSTANCE_FIXED 1
#include "motion_instances.inc"
