"""suspbench.optimise"""
