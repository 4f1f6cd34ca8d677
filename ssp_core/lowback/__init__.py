"""The two low-back models: Chaffin's L5/S1 (§6) and Schultz-Andersson's L4/L5 (§7)."""
