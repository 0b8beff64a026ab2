#version 450 core
// The mask needs depth alone (the paper's emissive, background-coloured surface).
void main() {}
