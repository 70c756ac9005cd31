"""suspbench.report"""
