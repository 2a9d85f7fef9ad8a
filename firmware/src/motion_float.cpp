/// The motion module's explicit instantiations for float (motion_instances.inc).
#define LIEACT_INSTANCE_SCALAR float
#include "motion_instances.inc"
