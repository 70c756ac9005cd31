"""suspbench.runner"""
