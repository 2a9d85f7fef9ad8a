/// The activation module's explicit instantiations for double (activation_instances.inc).
#define LIEACT_INSTANCE_SCALAR double
#include "activation_instances.inc"
