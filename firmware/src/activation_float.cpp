/// The activation module's explicit instantiations for float (activation_instances.inc).
#define LIEACT_INSTANCE_SCALAR float
#include "activation_instances.inc"
