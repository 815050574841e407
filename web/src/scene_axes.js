// Scene coordinates are the solver's: metres, z up (gravity along -z). Every module that needs
// "up" or the horizontal plane takes it from here; the three.js camera gets camera.up = UP.
export const UP = Object.freeze([0, 0, 1]);
export const UP_AXIS = 2; // index of the vertical coordinate
export const PLANE_AXES = Object.freeze([0, 1]); // horizontal coordinates (height-field grid)
