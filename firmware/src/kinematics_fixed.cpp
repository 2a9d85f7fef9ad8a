/// The kinematics module's explicit instantiations for LieFixed (kinematics_instances.inc).
#define LIEACT_INSTANCE_SCALAR LieFixed
#define LIEACT_INSTANCE_FIXED 1
#include "kinematics_instances.inc"
