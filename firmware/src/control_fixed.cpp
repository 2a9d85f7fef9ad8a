/// The control module's explicit instantiations for LieFixed (control_instances.inc).
#define LIEACT_INSTANCE_SCALAR LieFixed
#define LIEACT_INSTANCE_FIXED 1
#include "control_instances.inc"
