//! Plots: tripartite (four-way log) spectrum paper, PSA/SD against period, and their PNG
//! rasterization. [`chart`] is the generic SVG layer every plot is drawn with.

pub mod chart;
