//! NairnMPM XML input → [`fmpm::Model`]. (Being written.)
