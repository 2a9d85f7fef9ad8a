/// The lie module's explicit instantiations for LieFixed (lie_instances.inc).
#define LIEACT_INSTANCE_SCALAR LieFixed
#define LIEACT_INSTANCE_FIXED 1
#include "lie_instances.inc"
