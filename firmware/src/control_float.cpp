/// The control module's explicit instantiations for float (control_instances.inc).
#define LIEACT_INSTANCE_SCALAR float
#include "control_instances.inc"
