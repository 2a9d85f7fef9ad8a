// Explicit instantiations of the kinematics module for one scalar. Included by kinematics_<scalar>.cpp
// after `using S = <scalar>;` inside namespace lieact (headers declare these extern).
template class Chain<S, 6>;
template class Chain<S, 7>;
