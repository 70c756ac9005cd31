"""suspbench.config"""
